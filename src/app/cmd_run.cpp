// `ndtslam run INPUT --out DIR`: LiDAR odometry over a sequence (the graph comes next).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <filesystem>
#include <future>
#include <thread>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <sys/resource.h>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/graph/slam.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/odometry/vertical.hpp"
#include "ndtslam/urban/moving_filter.hpp"
#include "ndtslam/urban/traffic.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_config.hpp"
#include "run_world.hpp"
#include "sensor_choice.hpp"

namespace ndtslam::app {

namespace {

struct RunOptions {
    std::string input, out, config;
    bool print_config = false;
    CLI::App* cli = nullptr;  // to tell which flags were given
    std::string mode = "default";
    long start = 0, count = -1;
    std::string topic, gnss_topic, origin;
    std::vector<std::string> meta;
    double start_time = 0.0, duration = -1.0;
    int threads = 0;  // 0: all cores
    bool quiet = false;
    double map_voxel = 0.2;
    std::size_t map_max_voxels = 4000000;
    double vertical_correction = 0.0;
    std::string deskew = "off";
    std::string sensor = "auto";
    std::string world_frame = "first-scan";
    std::string edge_model = "paper";
    bool no_loops = false, remove_moving = false, keep_moving = false, no_ground = false;
    bool traffic = false;
    double traffic_radius = urban::TrafficConfig{}.radius;
};

// Peak resident memory of this process so far (MB).
double peakRssMb() {
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // Linux: kB
}

struct MapStats {
    std::size_t points = 0;
    unsigned parts = 1;
};

// map.pcd: the keyframe scans at their optimised poses, voxel centroids. At most max_voxels
// voxels are held at once: when the map is larger it is built in several passes over the
// keyframes, each pass a disjoint share of the voxels (VoxelCentroids' parts), appended to the
// file as it goes. The result is the same set of centroids whatever the number of passes.
MapStats writeMap(const std::string& path, const graph::Slam& slam, double voxel, std::size_t max_voxels,
                  const Eigen::Isometry3d& world) {
    const odometry::Odometry& odo = slam.odometry();
    for (unsigned parts = 1;; parts *= 4) {
        io::PcdStreamWriter writer(path);
        bool overflow = false;
        for (unsigned part = 0; part < parts && !overflow; ++part) {
            VoxelCentroids acc(voxel, part, parts);
            for (std::size_t k = 0; k < odo.numKeyframes() && !overflow; ++k) {
                if (!odo.hasKeyframeCloud(k)) continue;
                acc.add(odo.keyframeCloud(k), world * slam.graph().pose(int(k)));
                overflow = acc.size() > max_voxels && parts < (1u << 20);
            }
            if (!overflow) writer.append(acc.centroids());
        }
        if (!overflow) return {writer.finish(), parts};
    }
}

int runRun(const RunOptions& o) {
    const auto t_start = std::chrono::steady_clock::now();
    // Defaults of the mode, then the YAML file, then the flags given on the command line.
    auto given = [&](const char* flag) { return o.cli->count(flag) > 0; };
    graph::SlamConfig scfg = graph::SlamConfig::forMode(odometry::modeFromString(o.mode));
    scfg.odometry.ndt.num_threads = 0;  // all cores unless the YAML file or --threads says
    if (!o.config.empty()) applyYamlConfig(o.config, scfg);
    if (given("--mode")) {
        const odometry::Mode m = odometry::modeFromString(o.mode);
        if (m != scfg.odometry.mode) switchMode(scfg, m);
    }
    odometry::OdometryConfig& cfg = scfg.odometry;
    if (given("--threads")) {
        if (o.threads < 0) throw Error("--threads", "must be at least 1 (or 0 for all cores)");
        cfg.ndt.num_threads = o.threads;
    }
    // The result is bit-identical for any number of threads, so all cores by default.
    if (cfg.ndt.num_threads == 0) cfg.ndt.num_threads = int(std::max(1u, std::thread::hardware_concurrency()));
    if (given("--vertical-correction")) {
        if (!(std::abs(o.vertical_correction) < 5.0)) throw Error("--vertical-correction", "must be within +-5 deg");
        cfg.vertical_correction_deg = o.vertical_correction;
    }
    if (given("--deskew")) {
        cfg.deskew_times = o.deskew != "off";
        if (o.deskew == "cw") cfg.deskew_azimuth = -1;
        else if (o.deskew == "ccw") cfg.deskew_azimuth = 1;
        else if (o.deskew == "off" || o.deskew == "times") cfg.deskew_azimuth = 0;
        else throw Error("--deskew", "expected off, times, cw or ccw, got '" + o.deskew + "'");
    }
    if (given("--edge-model")) scfg.edge_model = graph::edgeModelFromString(o.edge_model);
    if (o.no_loops) scfg.loop.enabled = false;
    if (o.remove_moving && o.keep_moving) throw Error("--remove-moving", "cannot be combined with --keep-moving");
    if (o.remove_moving) scfg.odometry.remove_moving = true;
    if (o.keep_moving) scfg.odometry.remove_moving = false;
    if (o.no_ground) scfg.odometry.ground.enabled = false;
    validateConfig(scfg, o.config);
    if (o.print_config) {
        std::cout << configToYaml(scfg);
        return 0;
    }
    if (o.world_frame != "first-scan" && o.world_frame != "level")
        throw Error("--world-frame", "expected first-scan or level, got '" + o.world_frame + "'");
    if (o.world_frame == "level" && !o.gnss_topic.empty())
        throw Error("--world-frame", "level cannot be combined with --gnss-topic (the world is ENU)");
    if (o.input.empty()) throw Error("INPUT", "a sequence folder is required");
    for (const auto& m : o.meta)
        if (m.find('=') == std::string::npos || m.front() == '=')
            throw Error("--meta", "expected KEY=VALUE, got '" + m + "'");
    if (o.out.empty()) throw Error("--out", "is required");
    if (o.start < 0) throw Error("--start", "must be >= 0");
    if (!(o.map_voxel > 0.0)) throw Error("--map-voxel", "must be positive");
    if (o.map_max_voxels < 1000) throw Error("--map-max-voxels", "must be at least 1000");
    if (given("--start-time") && !(o.start_time >= 0.0)) throw Error("--start-time", "must be >= 0 s");
    if (given("--duration") && !(o.duration > 0.0)) throw Error("--duration", "must be positive s");
    auto seq = openScans(o.input, o.topic);
    for (const auto& w : seq->warnings)
        if (!o.quiet) std::cerr << "ndtslam: warning: " << w << "\n";
    std::size_t first = std::size_t(o.start);
    if (first >= seq->size())
        throw Error("--start", std::to_string(o.start) + " is past the last of " +
                                   std::to_string(seq->size()) + " scans");
    std::size_t last = o.count < 0 ? seq->size() : std::min(seq->size(), first + std::size_t(o.count));
    if (last <= first) throw Error("--count", "selects no scans");
    // --start-time / --duration: seconds after the first scan's time (as rosbag play -s / -u).
    if (given("--start-time") || given("--duration")) {
        const double from = seq->time(0) + o.start_time;
        const double to = o.duration > 0.0 ? from + o.duration : 1e300;
        while (first < last && seq->time(first) < from - 1e-9) ++first;
        std::size_t end = first;
        while (end < last && seq->time(end) <= to + 1e-9) ++end;
        last = end;
        if (last <= first)
            throw Error(given("--start-time") ? "--start-time" : "--duration",
                        "selects no scans (the input spans " + std::to_string(seq->time(seq->size() - 1) - seq->time(0)) + " s)");
    }

    const std::set<std::string> yaml = yamlKeys(o.config);
    const odometry::UserSet user{given("--deskew") || yaml.count("deskew") > 0,
                                 given("--vertical-correction") ||
                                     yaml.count("vertical_correction_deg") > 0,
                                 yaml.count("max_range") > 0};
    const SensorChoice sensor = chooseSensor(o.sensor, seq->load(first), seq->kitti_layout, user, cfg);
    if (!sensor.warning.empty() && !o.quiet)
        std::cerr << "ndtslam: warning: " << o.input << ": " << sensor.warning << "\n";
    graph::Slam slam(scfg);
    // Old keyframe scans go to an anonymous file in the temporary folder ($TMPDIR), so memory
    // does not grow with the length of the drive.
    {
        std::error_code ec;
        const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
        slam.setArchiveFolder(ec ? std::string("/tmp") : tmp.string());
    }
    // GNSS priors from a NavSatFix topic of the input bag, in local ENU about --origin (default:
    // the first fix).
    nlohmann::ordered_json gnss_json;
    if (!o.gnss_topic.empty()) {
        if (!io::looksLikeBag(o.input)) throw Error("--gnss-topic", "needs a ROS bag as INPUT; " + o.input + " is not one");
        std::optional<io::Geodetic> origin;
        if (!o.origin.empty()) {
            const std::vector<double> d = parseNumberList("--origin", o.origin, 3);
            if (std::abs(d[0]) > 90.0 || std::abs(d[1]) > 180.0)
                throw Error("--origin", "latitude or longitude out of range in '" + o.origin + "'");
            origin = io::Geodetic{d[0], d[1], d[2]};
        }
        const std::vector<io::GnssFix> fixes = io::readBagNavSatFix(o.input, o.gnss_topic);
        io::Geodetic used;
        const io::Trajectory enu = io::gnssToEnu(fixes, origin, &used);
        for (std::size_t k = 0; k < fixes.size(); ++k) {
            const io::GnssFix& f = fixes[k];
            Eigen::Vector3d sd(scfg.gnss.sigma_horizontal, scfg.gnss.sigma_horizontal, scfg.gnss.sigma_vertical);
            if (f.sd_e && f.sd_n && f.sd_u) sd = Eigen::Vector3d(*f.sd_e, *f.sd_n, *f.sd_u);
            slam.addPositionPrior(enu[k].t, enu[k].T.translation(), sd.cwiseProduct(sd).asDiagonal());
        }
        gnss_json["topic"] = o.gnss_topic;
        gnss_json["fixes"] = fixes.size();
        gnss_json["enu_origin"] = {used.lat, used.lon, used.h};
    }
    if (cfg.remove_moving) slam.setPointFilter(urban::odometryMovingFilter(cfg.voxel));
    double moving_removed = 0.0;
    std::size_t ground_scans = 0;
    std::ostringstream odo_tum, traffic_csv;
    std::vector<odometry::OdometryStep> steps;
    std::vector<std::optional<Eigen::Vector3d>> roads;
    if (!(o.traffic_radius > 0.0)) throw Error("--traffic-radius", "must be positive metres");
    urban::TrafficConfig tcfg;
    tcfg.radius = o.traffic_radius;
    std::vector<urban::Vehicle> prev_vehicles;
    double prev_t = 0.0, vehicle_sum = 0.0;
    traffic_csv << "t,vehicles,moving,parked,class\n" << std::setprecision(9);
    Progress progress(last - first, o.quiet);
    double load_ms = 0, pre_ms = 0, reg_ms = 0, map_ms = 0;
    std::size_t keyframes = 0, degenerate_scans = 0, skipped_scans = 0, unreliable = 0;
    // Loading and preparing a scan need no state: with 2+ threads the next scan is read and
    // preprocessed on another thread while this one is matched (same result as in order).
    struct Loaded {
        PointCloud scan;
        odometry::PreparedScan prepared;
        std::optional<Eigen::Vector3d> road;  // the scan's road normal (sensor frame)
        double load_ms = 0.0;
    };
    auto fetch = [&seq, &slam](std::size_t i) {
        Loaded l;
        const auto t0 = std::chrono::steady_clock::now();
        l.scan = seq->load(i);
        l.load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        l.prepared = slam.odometry().prepare(l.scan);
        l.road = odometry::roadNormal(l.scan);
        return l;
    };
    const std::launch policy = cfg.ndt.num_threads > 1 ? std::launch::async : std::launch::deferred;
    const auto t_loop = std::chrono::steady_clock::now();
    std::future<Loaded> next = std::async(policy, fetch, first);
    for (std::size_t i = first; i < last; ++i) {
        Loaded cur = next.get();
        if (i + 1 < last) next = std::async(policy, fetch, i + 1);
        const PointCloud& scan = cur.scan;
        load_ms += cur.load_ms;
        odometry::OdometryStep s;
        try {
            s = slam.process(seq->time(i), scan, &cur.prepared);
        } catch (const Error& e) {
            throw Error(seq->name(i), e.problem());
        }
        pre_ms += s.preprocess_ms;
        moving_removed += double(s.moving_removed);
        ground_scans += s.ground_matches > 0 ? 1 : 0;
        reg_ms += s.register_ms;
        map_ms += s.map_ms;
        keyframes += s.keyframe ? 1 : 0;
        degenerate_scans += s.degenerate ? 1 : 0;
        skipped_scans += s.skipped ? 1 : 0;
        unreliable += s.verdict.reliable ? 0 : 1;
        if (o.traffic) {
            std::vector<urban::Vehicle> v = urban::detectVehicles(scan, tcfg);
            if (i > first) urban::markMoving(v, prev_vehicles, s.T_prev_curr, s.t - prev_t, tcfg);
            int moving = 0;
            for (const auto& x : v) moving += x.moving ? 1 : 0;
            traffic_csv << s.t << ',' << v.size() << ',' << moving << ',' << int(v.size()) - moving << ','
                        << urban::trafficClass(double(v.size()), tcfg) << '\n';
            vehicle_sum += double(v.size());
            prev_vehicles = std::move(v);
            prev_t = s.t;
        }
        roads.push_back(cur.road);
        s.registration.hessian.setZero();  // not needed past this point
        s.plane_hessian.setZero();
        steps.push_back(s);
        progress.update(i - first + 1);
    }
    progress.finish();
    const double loop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loop).count();
    slam.finish();
    // With GNSS priors the world is ENU: the chained odometry is moved there too.
    const Eigen::Isometry3d world = outputWorld(o.world_frame, slam.priorsUsed() > 0, roads.front());
    for (const auto& s : steps) odo_tum << io::tumLine(s.t, world * slam.T_world_odom() * s.T_world_sensor);
    if (!o.gnss_topic.empty()) {
        gnss_json["priors_used"] = slam.priorsUsed();
        if (!slam.priorNote().empty()) {
            gnss_json["note"] = slam.priorNote();
            if (!o.quiet) std::cerr << "ndtslam: warning: " << o.input << ": " << slam.priorNote() << "\n";
        }
    }
    if (unreliable > 0 && !o.quiet)
        std::cerr << "ndtslam: warning: " << o.input << ": " << unreliable << " of "
                  << steps.size() << " matches are not reliable (reliability.csv, column reliable)\n";
    std::ostringstream tum, kitti, rel, loops;
    rel << "t,U_delta,U_t,U_N,U,reliability_m,radius95_m,iterations,converged,nvtl,matched_fraction,points,"
           "degenerate,ratio_t,ratio_r,distance_m,moving_objects,moving_mean,reliable,"
           "inlier_fraction,median_residual_m\n";
    rel << std::setprecision(9);
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const odometry::OdometryStep& s = steps[k];
        tum << io::tumLine(s.t, world * slam.optimized()[k]);
        kitti << io::kittiLine(world * slam.optimized()[k]);
        const auto& u = s.uncertainty;
        rel << s.t << ',' << u.U_delta << ',' << u.U_t << ',' << u.U_N << ',' << u.U << ','
            << u.reliability_m << ',' << slam.radius95()[k] << ',' << s.registration.iterations << ','
            << (k == 0 || s.registration.converged ? 1 : 0) << ',' << s.registration.nvtl << ','
            << s.registration.matched_fraction << ',' << s.points << ',' << (s.skipped ? 2 : s.degenerate ? 1 : 0)
            << ',' << s.ratio_t << ',' << s.ratio_r << ',' << slam.distance()[k] << ',' << s.moving_objects << ','
            << slam.movingMean()[k] << ',' << int(s.verdict.reliable) << ','
            << s.registration.inlier_fraction << ',' << s.registration.median_residual_m << '\n';
    }
    loops << "from_keyframe,to_keyframe,from_t,to_t,verified,accepted,residual_m,matched_fraction\n";
    std::size_t loops_accepted = 0;
    for (const auto& l : slam.loops()) {
        loops << l.from << ',' << l.to << ',' << slam.graph().time(l.from) << ','
              << slam.graph().time(l.to) << ',' << int(l.verified) << ',' << int(l.accepted) << ','
              << l.residual_m << ',' << l.matched << '\n';
        loops_accepted += l.accepted ? 1 : 0;
    }
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (!std::filesystem::is_directory(o.out, ec)) throw Error(o.out, "cannot create output folder");
    const std::string staged = o.out + "/.map.pcd.staged";
    const MapStats map = writeMap(staged, slam, o.map_voxel, o.map_max_voxels, world);
    const std::size_t scans = last - first;
    const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    nlohmann::ordered_json j;
    j["input"] = o.input;
    for (const auto& m : o.meta) j["meta"][m.substr(0, m.find('='))] = m.substr(m.find('=') + 1);
    j["config"] = nlohmann::ordered_json::parse(configToJson(scfg));
    j["sensor"] = {{"preset", sensor.preset}, {"evidence", sensor.evidence}};
    j["scans"] = scans;
    j["keyframes"] = keyframes;
    j["degenerate_scans"] = degenerate_scans;
    j["skipped_scans"] = skipped_scans;
    j["unreliable_matches"] = unreliable;
    j["loops_accepted"] = loops_accepted;
    if (o.traffic) {
        j["traffic_mean_vehicles"] = vehicle_sum / double(scans);
        j["traffic_class"] = urban::trafficClass(vehicle_sum / double(scans), tcfg);
        j["traffic_radius_m"] = tcfg.radius;
    }
    j["loop_candidates"] = slam.loops().size();
    j["world_frame"] = slam.priorsUsed() > 0 ? "enu" : o.world_frame == "level" ? "level" : "first scan";
    j["vertical_consistency"] = verticalJson(slam.optimized(), roads);
    if (!gnss_json.is_null()) j["gnss"] = gnss_json;
    if (cfg.remove_moving) j["moving_points_removed_per_scan"] = moving_removed / double(scans);
    if (cfg.ground.enabled && cfg.mode == odometry::Mode::Default) j["ground_scans"] = ground_scans;
    j["map_points"] = map.points;
    j["map_passes"] = map.parts;
    j["peak_rss_mb"] = peakRssMb();
    j["time_s"] = time_s;
    j["scans_per_s"] = double(scans) / time_s;
    // The scans alone (reading, matching, local map), without start-up, graph and outputs.
    j["loop_ms_per_scan"] = 1000.0 * loop_s / double(scans);
    j["stage_ms"] = {{"load", load_ms / scans}, {"preprocess", pre_ms / scans},
                     {"register", reg_ms / scans}, {"local_map", map_ms / scans},
                     {"graph", slam.graph_ms / scans}, {"loops", slam.loop_ms / scans}};

    try {
        std::vector<std::pair<std::string, std::string>> files = {{"odometry.tum", odo_tum.str()},
                         {"trajectory.tum", tum.str()},
                         {"trajectory.kitti", kitti.str()},
                         {"reliability.csv", rel.str()},
                         {"loops.csv", loops.str()},
                         {"run.json", j.dump(2) + "\n"}};
        if (o.traffic) files.push_back({"traffic.csv", traffic_csv.str()});
        writeAll(o.out, files);
    } catch (...) {
        std::filesystem::remove(staged, ec);
        throw;
    }
    std::filesystem::rename(staged, o.out + "/map.pcd", ec);
    if (ec) throw Error(o.out + "/map.pcd", "cannot move into place");
    if (!o.quiet)
        std::cerr << "ndtslam run: " << scans << " scans, " << keyframes << " keyframes, "
                  << std::fixed << std::setprecision(1) << double(scans) / time_s
                  << " scans/s -> " << o.out << "\n";
    return 0;
}

}  // namespace

Action addRunCommand(CLI::App& app) {
    auto o = std::make_shared<RunOptions>();
    CLI::App* sub = app.add_subcommand("run", "NDT odometry, pose graph and loop closure over a sequence of scans");
    o->cli = sub;
    sub->add_option("INPUT", o->input, "folder (KITTI layout or *.pcd/*.ply/*.bin) or ROS1 bag");
    sub->add_option("--topic", o->topic, "bag: PointCloud2 topic (default: the only one)");
    sub->add_option("--start-time", o->start_time, "s after the first scan to start at (with --start: whichever is later)");
    sub->add_option("--duration", o->duration, "s of scans to process (default all)");
    sub->add_option("--gnss-topic", o->gnss_topic,
                    "bag: NavSatFix topic as position priors (covariance from the messages, Huber); "
                    "outputs are then in local ENU");
    sub->add_option("--origin", o->origin, "ENU origin lat,lon,h for --gnss-topic (default: the first fix)");
    sub->add_option("--out", o->out, "output folder");
    sub->add_option("--config", o->config, "YAML file overriding the mode's defaults (keys as --print-config)");
    sub->add_flag("--print-config", o->print_config, "print the effective configuration as YAML and exit");
    sub->add_option("--mode", o->mode, "paper (scan-to-scan, as the paper) | default (scan-to-map)");
    sub->add_option("--start", o->start, "first scan index (default 0)");
    sub->add_option("--count", o->count, "number of scans (default all)");
    sub->add_option("--threads", o->threads, "threads (default 0: all cores; the result is the same for any number)");
    sub->add_option("--map-voxel", o->map_voxel, "voxel of the saved map.pcd in m (default 0.2)");
    sub->add_option("--map-max-voxels", o->map_max_voxels,
                    "voxels of map.pcd held at once; a larger map is built in several passes (default 4000000)");
    sub->add_option("--sensor", o->sensor,
                    "auto | none | kitti | hdl64e | hdl32e | vlp16 | os1-64: deskew direction, "
                    "vertical correction and range of the sensor; auto (default mode) guesses "
                    "it from the first scan's ring count or elevations (run.json: sensor)");
    sub->add_option("--world-frame", o->world_frame,
                    "first-scan (default, as evo and KITTI tools expect) | level: z along the "
                    "first scan's road normal");
    sub->add_option("--vertical-correction", o->vertical_correction,
                    "deg: lift each point's elevation angle (KITTI HDL-64E: 0.22)");
    sub->add_option("--deskew", o->deskew,
                    "off | times | cw | ccw: undistort with the constant-velocity motion; "
                    "scans with per-point times (bags) use them unless off (default); cw / ccw: "
                    "times of scans without them from the azimuth of a sensor spinning "
                    "clockwise / counter-clockwise seen from above (KITTI's HDL-64E: cw)");
    sub->add_option("--edge-model", o->edge_model,
                    "information of odometry edges: paper (eq 8-10) | hessian (NDT Laplace) | fixed | "
                    "geometry (eq 9's level, the scan's plane-Hessian shape)");
    sub->add_flag("--no-loops", o->no_loops, "disable loop closure");
    sub->add_flag("--no-ground", o->no_ground,
                  "default mode: keep NDT's height, roll and pitch (no ground term from the road)");
    sub->add_flag("--remove-moving", o->remove_moving,
                  "drop points of vehicles that moved since the previous scan (within 40 m; all of them while the "
                  "ego barely moves); on in default mode, this turns it on in paper mode");
    sub->add_flag("--keep-moving", o->keep_moving, "default mode: match moving vehicles too (no moving-object filter)");
    sub->add_flag("--traffic", o->traffic,
                  "count vehicles around the ego per scan (moving / parked) into traffic.csv");
    sub->add_option("--traffic-radius", o->traffic_radius, "m around the ego for --traffic (default 20)");
    sub->add_option("--meta", o->meta, "KEY=VALUE stored under run.json's \"meta\" (repeatable; batch keeps its input hash there)");
    sub->add_flag("--quiet", o->quiet, "no progress or summary on stderr");
    return [o] { return runRun(*o); };
}

}  // namespace ndtslam::app
