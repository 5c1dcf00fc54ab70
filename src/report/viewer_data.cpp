// The viewer's data from a run's (and an eval's) output folder.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/reliability_csv.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/report/viewer.hpp"

namespace ndtslam::report {

namespace {

// Index of the pose nearest in time to t within 0.05 s, or -1.
long nearest(const std::vector<ViewerPose>& poses, double t) {
    const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                     [](const ViewerPose& p, double x) { return p.t < x; });
    long best = -1;
    double best_dt = 0.05;
    for (auto c : {it, it == poses.begin() ? it : std::prev(it)}) {
        if (c == poses.end()) continue;
        if (std::abs(c->t - t) <= best_dt) best_dt = std::abs(c->t - t), best = long(c - poses.begin());
    }
    return best;
}

std::vector<ViewerPose> posesOf(const std::string& run_dir, std::vector<std::string>& notes) {
    std::vector<ViewerPose> poses;
    for (const io::StampedPose& p : io::readTum(run_dir + "/trajectory.tum")) {
        if (!p.T.matrix().allFinite()) throw Error(run_dir + "/trajectory.tum", "has a pose that is not finite");
        poses.push_back({p.t, p.T.translation(), 0.0, true, false, false, std::nullopt});
    }
    if (poses.empty()) throw Error(run_dir + "/trajectory.tum", "holds no pose");
    const std::string rel = run_dir + "/reliability.csv";
    std::vector<std::string> missing;
    for (const io::ReliabilityRow& r : io::readReliabilityCsv(rel, &missing)) {
        const long k = nearest(poses, r.t);
        if (k < 0) continue;
        poses[std::size_t(k)].radius95_m = std::isfinite(r.radius95_m) ? r.radius95_m : 0.0;
        poses[std::size_t(k)].reliable = r.reliable;
        poses[std::size_t(k)].degenerate = r.degenerate != 0;
        poses[std::size_t(k)].keyframe = r.keyframe;
    }
    if (std::find(missing.begin(), missing.end(), "keyframe") != missing.end())
        notes.push_back("reliability.csv has no keyframe column: keyframes are not shown");
    return poses;
}

void addLoops(const std::string& run_dir, ViewerData& d) {
    const std::string path = run_dir + "/loops.csv";
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return d.notes.push_back("no loops.csv: no loop closures shown");
    const auto cols = io::readCsvColumns(path, {"from_t", "to_t", "accepted"});
    for (std::size_t i = 0; i < cols.at("from_t").size(); ++i) {
        if (cols.at("accepted")[i] != 1.0) continue;
        const long a = nearest(d.poses, cols.at("from_t")[i]), b = nearest(d.poses, cols.at("to_t")[i]);
        if (a >= 0 && b >= 0) d.loops.emplace_back(d.poses[std::size_t(a)].position, d.poses[std::size_t(b)].position);
    }
}

// 2nd, 3rd, 4th, 11th, 21st, ...
std::string ordinal(std::size_t n) {
    const std::size_t last = n % 10, tens = n % 100;
    const char* suffix = tens >= 11 && tens <= 13 ? "th" : last == 1 ? "st" : last == 2 ? "nd" : last == 3 ? "rd" : "th";
    return std::to_string(n) + suffix;
}

void addMap(const std::string& run_dir, std::size_t budget, ViewerData& d) {
    io::ReadOptions options;
    options.allow_empty = true;
    const PointCloud map = io::readPointCloud(run_dir + "/map.pcd", options);
    if (map.empty()) return d.notes.push_back("map.pcd has no finite points: the trajectory alone is shown");
    const std::size_t stride = map.size() > budget ? (map.size() + budget - 1) / budget : 1;
    for (std::size_t i = 0; i < map.size(); i += stride) d.map.push_back(map.points[i]);  // finite: readPointCloud
    if (stride > 1)
        d.notes.push_back("map: every " + ordinal(stride) + " of " + std::to_string(map.size()) +
                          " points (--max-points)");
}

// eval's errors.csv: each epoch's 3D error onto the nearest pose, and the ground truth moved into
// the run's frame by the rigid fit of eval's (aligned) estimate onto the run's trajectory.
void addEval(const std::string& eval_dir, ViewerData& d) {
    const std::string path = eval_dir + "/errors.csv";
    const auto c = io::readCsvColumns(path, {"t", "error_3d_m", "est_e", "est_n", "est_u", "gt_e", "gt_n", "gt_u"});
    std::vector<Eigen::Vector3d> est, run, gt;
    for (std::size_t i = 0; i < c.at("t").size(); ++i) {
        const long k = nearest(d.poses, c.at("t")[i]);
        if (k < 0) continue;
        d.poses[std::size_t(k)].error_3d_m = c.at("error_3d_m")[i];
        est.emplace_back(c.at("est_e")[i], c.at("est_n")[i], c.at("est_u")[i]);
        run.push_back(d.poses[std::size_t(k)].position);
        gt.emplace_back(c.at("gt_e")[i], c.at("gt_n")[i], c.at("gt_u")[i]);
    }
    if (est.size() < 3) throw Error(path, "shares fewer than 3 epochs with the run's trajectory");
    Eigen::Matrix3Xd from(3, est.size()), to(3, est.size());
    for (std::size_t i = 0; i < est.size(); ++i) from.col(Eigen::Index(i)) = est[i], to.col(Eigen::Index(i)) = run[i];
    const Eigen::Matrix4d T = Eigen::umeyama(from, to, false);
    if (!T.allFinite()) throw Error(path, "its estimate cannot be fitted onto the run's trajectory");
    for (const Eigen::Vector3d& g : gt) d.truth.push_back((T * g.homogeneous()).head<3>());
}

}  // namespace

ViewerData loadViewerData(const std::string& run_dir, const std::optional<std::string>& eval_dir,
                          std::size_t max_map_points) {
    if (max_map_points < 1) throw Error("--max-points", "must be at least 1");
    std::error_code ec;
    if (!std::filesystem::is_directory(run_dir, ec)) throw Error(run_dir, "is not a run's output folder");
    ViewerData d;
    d.poses = posesOf(run_dir, d.notes);
    addLoops(run_dir, d);
    addMap(run_dir, max_map_points, d);
    if (eval_dir) addEval(*eval_dir, d);
    else d.notes.push_back("no eval folder: the trajectory is coloured by the match verdict, not by error");
    return d;
}

}  // namespace ndtslam::report
