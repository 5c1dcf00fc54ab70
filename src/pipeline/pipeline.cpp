// The offline pipeline: scans in order through odometry, the pose graph and loop closure.
#include "ndtslam/pipeline/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>

#include "ndtslam/core/error.hpp"
#include "ndtslam/urban/moving_filter.hpp"

namespace ndtslam::pipeline {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// What a scan needs before any state: read, preprocessed, its road normal. Made on another
// thread while the previous scan is matched (the same result as in order).
struct Loaded {
    PointCloud scan;
    odometry::PreparedScan prepared;
    std::optional<Eigen::Vector3d> road;  // sensor frame
    double load_ms = 0.0;
};

Loaded fetch(const io::ScanSequence& seq, const graph::Slam& slam, std::size_t i) {
    Loaded l;
    const auto t0 = std::chrono::steady_clock::now();
    l.scan = seq.load(i);
    l.load_ms = msSince(t0);
    l.prepared = slam.odometry().prepare(l.scan);
    l.road = odometry::roadNormal(l.scan);
    return l;
}

// Vehicles around the ego in this scan, moving or parked against the previous scan's.
class TrafficCounter {
  public:
    explicit TrafficCounter(const urban::TrafficConfig& c) : config_(c) {}
    TrafficRow count(const PointCloud& scan, const odometry::OdometryStep& s, bool first) {
        std::vector<urban::Vehicle> v = urban::detectVehicles(scan, config_);
        if (!first) urban::markMoving(v, previous_, s.T_prev_curr, s.t - previous_t_, config_);
        TrafficRow row;
        row.t = s.t;
        row.vehicles = int(v.size());
        for (const auto& x : v) row.moving += x.moving ? 1 : 0;
        row.traffic_class = urban::trafficClass(double(v.size()), config_);
        previous_ = std::move(v);
        previous_t_ = s.t;
        return row;
    }

  private:
    urban::TrafficConfig config_;
    std::vector<urban::Vehicle> previous_;
    double previous_t_ = 0.0;
};

void addToStats(Stats& st, const odometry::OdometryStep& s, double load_ms) {
    st.load_ms += load_ms;
    st.preprocess_ms += s.preprocess_ms;
    st.register_ms += s.register_ms;
    st.map_ms += s.map_ms;
    st.moving_points_removed += double(s.moving_removed);
    st.ground_scans += s.ground_matches > 0 ? 1 : 0;
    st.keyframes += s.keyframe ? 1 : 0;
    st.degenerate_scans += s.degenerate ? 1 : 0;
    st.skipped_scans += s.skipped ? 1 : 0;
    st.unreliable_matches += s.verdict.reliable ? 0 : 1;
}

// The scans [first, last) through `slam`, reading ahead on a second thread with 2+ threads.
void processScans(const io::ScanSequence& seq, std::size_t first, std::size_t last,
                  graph::Slam& slam, Result& r, const Hooks& hooks) {
    const Options& o = r.options;
    TrafficCounter traffic(o.traffic_config);
    const std::launch policy =
        o.slam.odometry.ndt.num_threads > 1 ? std::launch::async : std::launch::deferred;
    const auto t_loop = std::chrono::steady_clock::now();
    std::future<Loaded> next = std::async(policy, fetch, std::cref(seq), std::cref(slam), first);
    for (std::size_t i = first; i < last; ++i) {
        Loaded cur = next.get();
        if (i + 1 < last) next = std::async(policy, fetch, std::cref(seq), std::cref(slam), i + 1);
        odometry::OdometryStep s;
        try {
            s = slam.process(seq.time(i), cur.scan, &cur.prepared);
        } catch (const Error& e) {
            throw Error(seq.name(i), e.problem());
        }
        addToStats(r.stats, s, cur.load_ms);
        if (o.traffic) {
            r.traffic.push_back(traffic.count(cur.scan, s, i == first));
            r.stats.vehicles += double(r.traffic.back().vehicles);
        }
        r.roads.push_back(cur.road);
        s.registration.hessian.setZero();  // not needed past this point
        s.plane_hessian.setZero();
        r.steps.push_back(s);
        if (hooks.progress) hooks.progress(i - first + 1, last - first);
    }
    r.stats.loop_s = msSince(t_loop) / 1000.0;
}

Eigen::Isometry3d outputWorld(WorldFrame frame, bool enu,
                              const std::optional<Eigen::Vector3d>& first_road) {
    Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
    if (frame != WorldFrame::Level || enu) return world;
    if (!first_road) throw Error("--world-frame", "level: no road found in the first scan");
    world.linear() = odometry::levelRotation(*first_road);
    return world;
}

io::ReliabilityRow reliabilityRow(const odometry::OdometryStep& s, const graph::Slam& slam,
                                  std::size_t k) {
    io::ReliabilityRow row;
    const auto& u = s.uncertainty;
    row.t = s.t;
    row.U_delta = u.U_delta;
    row.U_t = u.U_t;
    row.U_N = u.U_N;
    row.U = u.U;
    row.reliability_m = u.reliability_m;
    row.radius95_m = slam.radius95()[k];
    row.iterations = s.registration.iterations;
    row.converged = k == 0 || s.registration.converged;
    row.nvtl = s.registration.nvtl;
    row.matched_fraction = s.registration.matched_fraction;
    row.points = double(s.points);
    row.degenerate = s.skipped ? 2 : s.degenerate ? 1 : 0;
    row.ratio_t = s.ratio_t;
    row.ratio_r = s.ratio_r;
    row.distance_m = slam.distance()[k];
    row.moving_objects = s.moving_objects;
    row.moving_mean = slam.movingMean()[k];
    row.reliable = s.verdict.reliable;
    row.inlier_fraction = s.registration.inlier_fraction;
    row.median_residual_m = s.registration.median_residual_m;
    return row;
}

// After the graph: poses in the output world, reliability rows, loops, the height check.
void collect(const graph::Slam& slam, Result& r) {
    const bool enu = slam.priorsUsed() > 0;
    r.world = outputWorld(r.options.world_frame, enu, r.roads.front());
    r.world_frame = enu                                          ? "enu"
                    : r.options.world_frame == WorldFrame::Level ? "level"
                                                                 : "first scan";
    r.priors_used = slam.priorsUsed();
    r.prior_note = slam.priorNote();
    for (std::size_t k = 0; k < r.steps.size(); ++k) {
        r.odometry.push_back(r.world * slam.T_world_odom() * r.steps[k].T_world_sensor);
        r.optimized.push_back(r.world * slam.optimized()[k]);
        r.reliability.push_back(reliabilityRow(r.steps[k], slam, k));
    }
    r.loops = slam.loops();
    for (const auto& l : r.loops) {
        r.loop_from_t.push_back(slam.graph().time(l.from));
        r.loop_to_t.push_back(slam.graph().time(l.to));
        r.stats.loops_accepted += l.accepted ? 1 : 0;
    }
    r.vertical = odometry::verticalConsistency(slam.optimized(), r.roads);
    r.stats.graph_ms = slam.graph_ms;
    r.stats.loops_ms = slam.loop_ms;
}

}  // namespace

WorldFrame worldFrameFromString(const std::string& s) {
    if (s == "first-scan") return WorldFrame::FirstScan;
    if (s == "level") return WorldFrame::Level;
    throw Error("--world-frame", "expected first-scan or level, got '" + s + "'");
}

Result run(const Options& options, const io::ScanSequence& scans, const Hooks& hooks) {
    const std::size_t first = options.first, last = std::min(options.last, scans.size());
    if (first >= last) throw Error("scans", "the selection holds no scans");
    Result r;
    r.options = options;
    odometry::OdometryConfig& odo = r.options.slam.odometry;
    r.sensor =
        chooseSensor(options.sensor, scans.load(first), scans.kitti_layout, options.user, odo);
    if (!r.sensor.warning.empty() && hooks.warning) hooks.warning(r.sensor.warning);
    auto slam = std::make_shared<graph::Slam>(r.options.slam);
    // Old keyframe scans go to an anonymous file, so memory does not grow with the drive.
    std::string archive = options.archive_folder;
    if (archive.empty()) {
        std::error_code ec;
        const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
        archive = ec ? std::string("/tmp") : tmp.string();
    }
    slam->setArchiveFolder(archive);
    for (const PositionPrior& p : options.priors)
        slam->addPositionPrior(p.t, p.position, p.covariance);
    if (odo.remove_moving) slam->setPointFilter(urban::odometryMovingFilter(odo.voxel));
    processScans(scans, first, last, *slam, r, hooks);
    slam->finish();
    r.stats.scans = last - first;
    collect(*slam, r);
    if (!r.prior_note.empty() && hooks.warning) hooks.warning(r.prior_note);
    if (r.stats.unreliable_matches > 0 && hooks.warning)
        hooks.warning(std::to_string(r.stats.unreliable_matches) + " of " +
                      std::to_string(r.steps.size()) +
                      " matches are not reliable (reliability.csv, column reliable)");
    r.slam = std::move(slam);
    return r;
}

}  // namespace ndtslam::pipeline
