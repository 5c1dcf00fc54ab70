// `ndtslam run INPUT --out DIR`: LiDAR odometry over a sequence (the graph comes next).
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/graph/slam.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/urban/traffic.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_config.hpp"

namespace ndtslam::app {

namespace {

struct RunOptions {
    std::string input, out, config;
    bool print_config = false;
    CLI::App* cli = nullptr;  // to tell which flags were given
    std::string mode = "default";
    long start = 0, count = -1;
    int threads = 1;
    bool quiet = false;
    double map_voxel = 0.2;
    double vertical_correction = 0.0;
    std::string deskew = "off";
    std::string edge_model = "paper";
    bool no_loops = false, remove_moving = false;
    bool traffic = false;
    double traffic_radius = urban::TrafficConfig{}.radius;
};

int runRun(const RunOptions& o) {
    const auto t_start = std::chrono::steady_clock::now();
    // Defaults of the mode, then the YAML file, then the flags given on the command line.
    auto given = [&](const char* flag) { return o.cli->count(flag) > 0; };
    graph::SlamConfig scfg;
    scfg.odometry = odometry::OdometryConfig::forMode(odometry::modeFromString(o.mode));
    if (!o.config.empty()) applyYamlConfig(o.config, scfg);
    if (given("--mode")) {
        const odometry::Mode m = odometry::modeFromString(o.mode);
        if (m != scfg.odometry.mode) scfg.odometry = odometry::OdometryConfig::forMode(m);
    }
    odometry::OdometryConfig& cfg = scfg.odometry;
    if (given("--threads")) {
        if (o.threads < 1) throw Error("--threads", "must be at least 1");
        cfg.ndt.num_threads = o.threads;
    }
    if (given("--vertical-correction")) {
        if (!(std::abs(o.vertical_correction) < 5.0)) throw Error("--vertical-correction", "must be within +-5 deg");
        cfg.vertical_correction_deg = o.vertical_correction;
    }
    if (given("--deskew")) {
        if (o.deskew == "cw") cfg.deskew_azimuth = -1;
        else if (o.deskew == "ccw") cfg.deskew_azimuth = 1;
        else if (o.deskew == "off") cfg.deskew_azimuth = 0;
        else throw Error("--deskew", "expected off, cw or ccw, got '" + o.deskew + "'");
    }
    if (given("--edge-model")) scfg.edge_model = graph::edgeModelFromString(o.edge_model);
    if (o.no_loops) scfg.loop.enabled = false;
    if (o.remove_moving) scfg.odometry.remove_moving = true;
    validateConfig(scfg, o.config);
    if (o.print_config) {
        std::cout << configToYaml(scfg);
        return 0;
    }
    if (o.input.empty()) throw Error("INPUT", "a sequence folder is required");
    if (o.out.empty()) throw Error("--out", "is required");
    if (o.start < 0) throw Error("--start", "must be >= 0");
    if (!(o.map_voxel > 0.0)) throw Error("--map-voxel", "must be positive");
    auto seq = (sim::isReplayFolder(o.input) ? sim::openReplay(o.input) : io::openSequence(o.input));
    for (const auto& w : seq->warnings)
        if (!o.quiet) std::cerr << "ndtslam: warning: " << w << "\n";
    const std::size_t first = std::size_t(o.start);
    if (first >= seq->size())
        throw Error("--start", std::to_string(o.start) + " is past the last of " +
                                   std::to_string(seq->size()) + " scans");
    const std::size_t last = o.count < 0 ? seq->size() : std::min(seq->size(), first + std::size_t(o.count));
    if (last <= first) throw Error("--count", "selects no scans");

    graph::Slam slam(scfg);
    if (cfg.remove_moving) {
        // Vehicles within 40 m: farther ones hold few points.
        urban::TrafficConfig fc;
        fc.radius = 40.0;
        auto filter = std::make_shared<urban::MovingObjectFilter>(fc);
        slam.setPointFilter([filter](const PointCloud& scan, const Eigen::Isometry3d& T, double dt, std::size_t& removed) {
            return (*filter)(scan, T, dt, removed);
        });
    }
    double moving_removed = 0.0;
    std::ostringstream odo_tum, traffic_csv;
    std::vector<odometry::OdometryStep> steps;
    if (!(o.traffic_radius > 0.0)) throw Error("--traffic-radius", "must be positive metres");
    urban::TrafficConfig tcfg;
    tcfg.radius = o.traffic_radius;
    std::vector<urban::Vehicle> prev_vehicles;
    double prev_t = 0.0, vehicle_sum = 0.0;
    traffic_csv << "t,vehicles,moving,parked,class\n" << std::setprecision(9);
    Progress progress(last - first, o.quiet);
    double load_ms = 0, pre_ms = 0, reg_ms = 0, map_ms = 0;
    std::size_t keyframes = 0;
    for (std::size_t i = first; i < last; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const PointCloud scan = seq->load(i);
        load_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        odometry::OdometryStep s;
        try {
            s = slam.process(seq->time(i), scan);
        } catch (const Error& e) {
            throw Error(seq->name(i), e.problem());
        }
        pre_ms += s.preprocess_ms;
        moving_removed += double(s.moving_removed);
        reg_ms += s.register_ms;
        map_ms += s.map_ms;
        keyframes += s.keyframe ? 1 : 0;
        odo_tum << io::tumLine(s.t, s.T_world_sensor);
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
        s.registration.hessian.setZero();  // not needed past this point
        steps.push_back(s);
        progress.update(i - first + 1);
    }
    progress.finish();
    slam.finish();
    std::ostringstream tum, kitti, rel, loops;
    rel << "t,U_delta,U_t,U_N,U,reliability_m,radius95_m,iterations,converged,nvtl,matched_fraction\n";
    rel << std::setprecision(9);
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const odometry::OdometryStep& s = steps[k];
        tum << io::tumLine(s.t, slam.optimized()[k]);
        kitti << io::kittiLine(slam.optimized()[k]);
        const auto& u = s.uncertainty;
        rel << s.t << ',' << u.U_delta << ',' << u.U_t << ',' << u.U_N << ',' << u.U << ','
            << u.reliability_m << ',' << slam.radius95()[k] << ',' << s.registration.iterations << ','
            << (k == 0 || s.registration.converged ? 1 : 0) << ',' << s.registration.nvtl << ','
            << s.registration.matched_fraction << '\n';
    }
    loops << "from_keyframe,to_keyframe,from_t,to_t,verified,accepted,residual_m,matched_fraction\n";
    std::size_t loops_accepted = 0;
    for (const auto& l : slam.loops()) {
        loops << l.from << ',' << l.to << ',' << slam.graph().time(l.from) << ','
              << slam.graph().time(l.to) << ',' << int(l.verified) << ',' << int(l.accepted) << ','
              << l.residual_m << ',' << l.matched << '\n';
        loops_accepted += l.accepted ? 1 : 0;
    }
    // Global map from the keyframe poses, voxelized.
    PointCloud map;
    const auto& kfs = slam.odometry().keyframes();
    for (std::size_t k = 0; k < kfs.size(); ++k) {
        const PointCloud w = transformed(*kfs[k].second, slam.graph().pose(int(k)));
        map.points.insert(map.points.end(), w.points.begin(), w.points.end());
    }
    map = voxelDownsample(map, o.map_voxel);
    const std::size_t scans = last - first;
    const double time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    nlohmann::ordered_json j;
    j["input"] = o.input;
    j["config"] = nlohmann::ordered_json::parse(configToJson(scfg));
    j["scans"] = scans;
    j["keyframes"] = keyframes;
    j["loops_accepted"] = loops_accepted;
    if (o.traffic) {
        j["traffic_mean_vehicles"] = vehicle_sum / double(scans);
        j["traffic_class"] = urban::trafficClass(vehicle_sum / double(scans), tcfg);
        j["traffic_radius_m"] = tcfg.radius;
    }
    j["loop_candidates"] = slam.loops().size();
    if (cfg.remove_moving) j["moving_points_removed_per_scan"] = moving_removed / double(scans);
    j["map_points"] = map.size();
    j["time_s"] = time_s;
    j["scans_per_s"] = double(scans) / time_s;
    j["stage_ms"] = {{"load", load_ms / scans}, {"preprocess", pre_ms / scans},
                     {"register", reg_ms / scans}, {"local_map", map_ms / scans},
                     {"graph", slam.graph_ms / scans}, {"loops", slam.loop_ms / scans}};

    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (!std::filesystem::is_directory(o.out, ec)) throw Error(o.out, "cannot create output folder");
    const std::string staged = o.out + "/.map.pcd.staged";
    io::writePcd(staged, map);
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
    sub->add_option("INPUT", o->input, "folder: KITTI layout or *.pcd/*.ply/*.bin");
    sub->add_option("--out", o->out, "output folder");
    sub->add_option("--config", o->config, "YAML file overriding the mode's defaults (keys as --print-config)");
    sub->add_flag("--print-config", o->print_config, "print the effective configuration as YAML and exit");
    sub->add_option("--mode", o->mode, "paper (scan-to-scan, as the paper) | default (scan-to-map)");
    sub->add_option("--start", o->start, "first scan index (default 0)");
    sub->add_option("--count", o->count, "number of scans (default all)");
    sub->add_option("--threads", o->threads, "worker threads for NDT");
    sub->add_option("--map-voxel", o->map_voxel, "voxel of the saved map.pcd in m (default 0.2)");
    sub->add_option("--vertical-correction", o->vertical_correction,
                    "deg: lift each point's elevation angle (KITTI HDL-64E: 0.22)");
    sub->add_option("--deskew", o->deskew,
                    "off | cw | ccw: undistort with the constant-velocity motion, point times "
                    "from the azimuth of a sensor spinning clockwise / counter-clockwise seen "
                    "from above (KITTI's HDL-64E: cw)");
    sub->add_option("--edge-model", o->edge_model,
                    "information of odometry edges: paper (eq 8-10) | hessian (NDT Laplace) | fixed");
    sub->add_flag("--no-loops", o->no_loops, "disable loop closure");
    sub->add_flag("--remove-moving", o->remove_moving,
                  "drop points of vehicles that moved since the previous scan (within 40 m)");
    sub->add_flag("--traffic", o->traffic,
                  "count vehicles around the ego per scan (moving / parked) into traffic.csv");
    sub->add_option("--traffic-radius", o->traffic_radius, "m around the ego for --traffic (default 20)");
    sub->add_flag("--quiet", o->quiet, "no progress or summary on stderr");
    return [o] { return runRun(*o); };
}

}  // namespace ndtslam::app
