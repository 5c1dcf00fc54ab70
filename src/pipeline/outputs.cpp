// The files of a run: trajectories, reliability.csv, loops.csv, traffic.csv, run.json, map.pcd.
#include <sys/resource.h>

#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/pipeline.hpp"
#include "map_points.hpp"

namespace ndtslam::pipeline {

namespace {

using json = nlohmann::ordered_json;

// Peak resident memory of this process so far (MB).
double peakRssMb() {
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // Linux: kB
}

json verticalJson(const odometry::VerticalConsistency& v) {
    return {{"steps", v.scans},
            {"distance_m", v.distance_m},
            {"off_road_m", v.off_road_m},
            {"off_road_per_100m", v.distance_m > 0.0 ? 100.0 * v.off_road_m / v.distance_m : 0.0},
            {"mean_angle_deg", v.mean_angle_deg},
            {"max_abs_angle_deg", v.max_abs_angle_deg}};
}

json parseObject(const std::string& text, const char* what) {
    json j = json::parse(text.empty() ? "{}" : text, nullptr, false);
    if (!j.is_object()) throw Error(what, "is not a JSON object");
    return j;
}

json statsJson(const Result& r) {
    const Stats& s = r.stats;
    const double n = double(s.scans);
    json j;
    j["sensor"] = {{"preset", r.sensor.preset}, {"evidence", r.sensor.evidence}};
    j["scans"] = s.scans;
    j["keyframes"] = s.keyframes;
    j["degenerate_scans"] = s.degenerate_scans;
    j["skipped_scans"] = s.skipped_scans;
    j["unreliable_matches"] = s.unreliable_matches;
    j["loops_accepted"] = s.loops_accepted;
    if (r.options.traffic) {
        j["traffic_mean_vehicles"] = s.vehicles / n;
        j["traffic_class"] = urban::trafficClass(s.vehicles / n, r.options.traffic_config);
        j["traffic_radius_m"] = r.options.traffic_config.radius;
    }
    j["loop_candidates"] = r.loops.size();
    j["world_frame"] = r.world_frame;
    j["vertical_consistency"] = verticalJson(r.vertical);
    const odometry::ElevationError& e = r.elevation_error;
    j["vertical_consistency"]["elevation_error"] = {
        {"pairs", e.pairs},
        {"median_deg", e.median_deg},
        {"p25_deg", e.p25_deg},
        {"p75_deg", e.p75_deg},
        {"correction_applied_deg", r.options.slam.odometry.vertical_correction_deg}};
    return j;
}

json runJson(const Result& r, const OutputOptions& o, const MapStats& map) {
    const Stats& s = r.stats;
    const double n = double(s.scans);
    json j = parseObject(o.run_json_head, "run.json head");
    const json stats = statsJson(r);
    for (const auto& [k, v] : stats.items()) j[k] = v;
    if (!o.gnss_json.empty()) {
        json g = parseObject(o.gnss_json, "run.json gnss");
        g["priors_used"] = r.priors_used;
        if (!r.prior_note.empty()) g["note"] = r.prior_note;
        j["gnss"] = g;
    }
    const odometry::OdometryConfig& cfg = r.options.slam.odometry;
    if (cfg.remove_moving) j["moving_points_removed_per_scan"] = s.moving_points_removed / n;
    if (cfg.ground.enabled && cfg.mode == odometry::Mode::Default)
        j["ground_scans"] = s.ground_scans;
    j["map_points"] = map.points;
    j["map_passes"] = map.parts;
    j["peak_rss_mb"] = peakRssMb();
    const double time_s = o.time_s > 0.0 ? o.time_s : s.loop_s;
    j["time_s"] = time_s;
    j["scans_per_s"] = n / time_s;
    j["loop_ms_per_scan"] = 1000.0 * s.loop_s / n;
    j["stage_ms"] = {{"load", s.load_ms / n},         {"preprocess", s.preprocess_ms / n},
                     {"register", s.register_ms / n}, {"local_map", s.map_ms / n},
                     {"graph", s.graph_ms / n},       {"loops", s.loops_ms / n}};
    return j;
}

std::string trajectoryText(const Result& r, const std::vector<Eigen::Isometry3d>& poses,
                           bool kitti) {
    std::ostringstream out;
    for (std::size_t k = 0; k < r.steps.size(); ++k)
        out << (kitti ? io::kittiLine(poses[k]) : io::tumLine(r.steps[k].t, poses[k]));
    return out.str();
}

std::string loopsCsv(const Result& r) {
    std::ostringstream out;
    out << "from_keyframe,to_keyframe,from_t,to_t,verified,accepted,residual_m,matched_fraction\n";
    for (std::size_t i = 0; i < r.loops.size(); ++i) {
        const graph::LoopRecord& l = r.loops[i];
        out << l.from << ',' << l.to << ',' << r.loop_from_t[i] << ',' << r.loop_to_t[i] << ','
            << int(l.verified) << ',' << int(l.accepted) << ',' << l.residual_m << ',' << l.matched
            << '\n';
    }
    return out.str();
}

std::string trafficCsv(const Result& r) {
    std::ostringstream out;
    out << "t,vehicles,moving,parked,class\n" << std::setprecision(9);
    for (const TrafficRow& t : r.traffic)
        out << t.t << ',' << t.vehicles << ',' << t.moving << ',' << t.vehicles - t.moving << ','
            << t.traffic_class << '\n';
    return out.str();
}

}  // namespace

namespace {

// Adds the keyframe scans at their optimised poses (in `world`) to `acc`; false as soon as it
// holds more than max_voxels voxels.
bool addKeyframes(VoxelCentroids& acc, const graph::Slam& slam, const Eigen::Isometry3d& world,
                  std::size_t max_voxels) {
    const odometry::Odometry& odo = slam.odometry();
    for (std::size_t k = 0; k < odo.numKeyframes(); ++k) {
        if (!odo.hasKeyframeCloud(k)) continue;
        acc.add(odo.keyframeCloud(k), world * slam.graph().pose(int(k)));
        if (acc.size() > max_voxels) return false;
    }
    return true;
}

}  // namespace

MapStats writeMap(const std::string& path, const Result& result, double voxel,
                  std::size_t max_voxels) {
    if (!result.slam) throw Error(path, "the result holds no keyframes");
    for (unsigned parts = 1;; parts *= 4) {
        io::PcdStreamWriter writer(path);
        bool overflow = false;
        for (unsigned part = 0; part < parts && !overflow; ++part) {
            VoxelCentroids acc(voxel, part, parts);
            overflow = !addKeyframes(acc, *result.slam, result.world, parts < (1u << 20) ? max_voxels : SIZE_MAX);
            if (!overflow) writer.append(acc.centroids());
        }
        if (!overflow) return {writer.finish(), parts};
    }
}

PointCloud keyframeMap(const graph::Slam& slam, const Eigen::Isometry3d& world, double voxel) {
    VoxelCentroids acc(voxel);
    addKeyframes(acc, slam, world, SIZE_MAX);
    PointCloud map;
    map.points = acc.centroids();
    return map;
}

PointCloud mapCloud(const Result& result, double voxel) {
    if (!result.slam) throw Error("map", "the result holds no keyframes");
    return keyframeMap(*result.slam, result.world, voxel);
}

MapStats writeOutputs(const std::string& dir, const Result& r, const OutputOptions& o) {
    if (!(o.map_voxel > 0.0)) throw Error("--map-voxel", "must be positive");
    std::error_code ec;
    const bool created = !std::filesystem::exists(dir, ec);
    std::filesystem::create_directories(dir, ec);
    if (!std::filesystem::is_directory(dir, ec)) throw Error(dir, "cannot create output folder");
    const std::string staged = dir + "/.map.pcd.staged";
    try {
        const MapStats map = writeMap(staged, r, o.map_voxel, o.map_max_voxels);
        std::vector<std::pair<std::string, std::string>> files = {
            {"odometry.tum", trajectoryText(r, r.odometry, false)},
            {"trajectory.tum", trajectoryText(r, r.optimized, false)},
            {"trajectory.kitti", trajectoryText(r, r.optimized, true)},
            {"reliability.csv", io::formatReliabilityCsv(r.reliability)},
            {"loops.csv", loopsCsv(r)},
            {"run.json", runJson(r, o, map).dump(2) + "\n"}};
        if (r.options.traffic) files.push_back({"traffic.csv", trafficCsv(r)});
        io::writeFilesAtomically(dir, files);
        std::filesystem::rename(staged, dir + "/map.pcd", ec);
        if (ec) throw Error(dir + "/map.pcd", "cannot move into place");
        return map;
    } catch (...) {
        std::filesystem::remove(staged, ec);
        if (created) std::filesystem::remove_all(dir, ec);  // a folder of ours: nothing half-written stays
        throw;
    }
}

}  // namespace ndtslam::pipeline
