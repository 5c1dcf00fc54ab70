// `ndtslam run INPUT --out DIR`: the pipeline (odometry, pose graph, loop closure) over a
// sequence of scans.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "ndtslam/pipeline/pipeline.hpp"
#include "output.hpp"
#include "progress.hpp"

namespace ndtslam::app {

namespace {

struct RunOptions {
    std::string input, out, config;
    bool print_config = false, print_config_keys = false;
    CLI::App* cli = nullptr;  // to tell which flags were given
    std::string mode = "default";
    long start = 0, count = -1;
    std::string topic, gnss_topic, origin;
    std::vector<std::string> meta;
    double start_time = 0.0, duration = -1.0;
    int threads = 0;  // 0: all cores
    bool quiet = false;
    pipeline::OutputOptions output;
    double vertical_correction = 0.0;
    std::string deskew = "off";
    std::string sensor = "auto";
    std::string world_frame = "first-scan";
    std::string edge_model = "paper";
    bool loops = false, no_loops = false, remap_degenerate = false, remove_moving = false,
         keep_moving = false, no_ground = false;
    bool traffic = false;
    double traffic_radius = urban::TrafficConfig{}.radius;
    bool given(const char* flag) const { return cli->count(flag) > 0; }
};

// The mode's preset (--mode, else the YAML file's, else default mode), then the YAML file,
// then the flags given on the command line.
pipeline::LoadedConfig slamConfig(const RunOptions& o) {
    std::optional<odometry::Mode> mode;
    if (o.given("--mode")) mode = odometry::modeFromString(o.mode);
    pipeline::LoadedConfig loaded = o.config.empty() ? pipeline::configFromYaml("", "", mode)
                                                     : pipeline::loadConfigFile(o.config, mode);
    graph::SlamConfig& scfg = loaded.config;
    odometry::OdometryConfig& cfg = scfg.odometry;
    // The result is bit-identical for any number of threads, so all cores unless told.
    if (o.given("--threads") && o.threads < 0) throw Error("--threads", "must be at least 1 (or 0 for all cores)");
    pipeline::resolveThreads(loaded, o.given("--threads") ? std::optional<int>(o.threads) : std::nullopt);
    if (o.given("--vertical-correction")) {
        if (!(std::abs(o.vertical_correction) < 5.0))
            throw Error("--vertical-correction", "must be within +-5 deg");
        cfg.vertical_correction_deg = o.vertical_correction;
    }
    if (o.given("--deskew")) {  // off | times | the azimuth model's words
        cfg.deskew_times = o.deskew != "off";
        cfg.deskew_azimuth =
            o.deskew == "times" ? 0 : odometry::deskewAzimuthFromString(o.deskew, "--deskew");
    }
    if (o.given("--edge-model")) scfg.edge_model = graph::edgeModelFromString(o.edge_model);
    if (o.loops && o.no_loops) throw Error("--loops", "cannot be combined with --no-loops");
    if (o.loops) scfg.loop.enabled = true;
    if (o.no_loops) scfg.loop.enabled = false;
    if (o.remap_degenerate) scfg.odometry.remap_degenerate = true;
    if (o.remove_moving && o.keep_moving)
        throw Error("--remove-moving", "cannot be combined with --keep-moving");
    if (o.remove_moving) scfg.odometry.remove_moving = true;
    if (o.keep_moving) scfg.odometry.remove_moving = false;
    if (o.no_ground) scfg.odometry.ground.enabled = false;
    pipeline::validateConfig(scfg, o.config);
    return loaded;
}

// Throws Error naming the option for a bad value; returns the world frame asked for.
pipeline::WorldFrame checkOptions(const RunOptions& o) {
    const pipeline::WorldFrame frame = pipeline::worldFrameFromString(o.world_frame);
    if (frame == pipeline::WorldFrame::Level && !o.gnss_topic.empty())
        throw Error("--world-frame",
                    "level cannot be combined with --gnss-topic (the world is ENU)");
    if (o.input.empty()) throw Error("INPUT", "a sequence folder is required");
    for (const auto& m : o.meta)
        if (m.find('=') == std::string::npos || m.front() == '=')
            throw Error("--meta", "expected KEY=VALUE, got '" + m + "'");
    if (o.out.empty()) throw Error("--out", "is required");
    if (o.start < 0) throw Error("--start", "must be >= 0");
    if (!(o.output.map_voxel > 0.0)) throw Error("--map-voxel", "must be positive");
    if (o.output.map_max_voxels < 1000) throw Error("--map-max-voxels", "must be at least 1000");
    if (o.given("--start-time") && !(o.start_time >= 0.0))
        throw Error("--start-time", "must be >= 0 s");
    if (o.given("--duration") && !(o.duration > 0.0))
        throw Error("--duration", "must be positive s");
    if (!(o.traffic_radius > 0.0)) throw Error("--traffic-radius", "must be positive metres");
    return frame;
}

// Scans [first, last) from --start/--count, then --start-time/--duration: seconds after the
// first scan's time (as rosbag play -s / -u).
void selectScans(const RunOptions& o, const io::ScanSequence& seq, pipeline::Options& p) {
    std::size_t first = std::size_t(o.start);
    if (first >= seq.size())
        throw Error("--start", std::to_string(o.start) + " is past the last of " +
                                   std::to_string(seq.size()) + " scans");
    std::size_t last =
        o.count < 0 ? seq.size() : std::min(seq.size(), first + std::size_t(o.count));
    if (last <= first) throw Error("--count", "selects no scans");
    if (o.given("--start-time") || o.given("--duration")) {
        const double from = seq.time(0) + o.start_time;
        const double to = o.duration > 0.0 ? from + o.duration : 1e300;
        while (first < last && seq.time(first) < from - 1e-9) ++first;
        std::size_t end = first;
        while (end < last && seq.time(end) <= to + 1e-9) ++end;
        last = end;
        if (last <= first)
            throw Error(o.given("--start-time") ? "--start-time" : "--duration",
                        "selects no scans (the input spans " +
                            std::to_string(seq.time(seq.size() - 1) - seq.time(0)) + " s)");
    }
    p.first = first;
    p.last = last;
}

// GNSS priors from a NavSatFix topic of the input bag, in local ENU about --origin (default:
// the first fix); returns run.json's "gnss" head.
nlohmann::ordered_json gnssPriors(const RunOptions& o, const graph::GnssConfig& g,
                                  pipeline::Options& p) {
    if (!io::looksLikeBag(o.input))
        throw Error("--gnss-topic", "needs a ROS bag as INPUT; " + o.input + " is not one");
    std::optional<io::Geodetic> origin;
    if (!o.origin.empty()) {
        const std::vector<double> d = parseNumberList("--origin", o.origin, 3);
        if (std::abs(d[0]) > 90.0 || std::abs(d[1]) > 180.0)
            throw Error("--origin", "latitude or longitude out of range in '" + o.origin + "'");
        origin = io::Geodetic{d[0], d[1], d[2]};
    }
    const std::vector<io::GnssFix> fixes = io::readBagNavSatFix(o.input, o.gnss_topic);
    io::Geodetic used;
    p.priors = pipeline::priorsFromFixes(fixes, g, origin, &used);
    return {{"topic", o.gnss_topic},
            {"fixes", fixes.size()},
            {"enu_origin", {used.lat, used.lon, used.h}}};
}

int runRun(RunOptions& o) {
    const auto t_start = std::chrono::steady_clock::now();
    if (o.print_config_keys) {
        for (const pipeline::ConfigKey& k : pipeline::configKeys())
            std::cout << k.key << '\t' << k.default_value << '\t' << k.paper_value << '\t'
                      << k.meaning << '\n';
        return 0;
    }
    pipeline::Options p;
    const pipeline::LoadedConfig loaded = slamConfig(o);
    p.slam = loaded.config;
    if (o.print_config) {
        std::cout << pipeline::configToYaml(p.slam);
        return 0;
    }
    p.world_frame = checkOptions(o);
    p.sensor = o.sensor;
    p.traffic = o.traffic;
    p.traffic_config.radius = o.traffic_radius;
    auto warn = [&](const std::string& w) {
        if (!o.quiet) std::cerr << "ndtslam: warning: " << o.input << ": " << w << "\n";
    };
    auto seq = openScans(o.input, o.topic);
    for (const auto& w : seq->warnings)
        if (!o.quiet) std::cerr << "ndtslam: warning: " << w << "\n";
    selectScans(o, *seq, p);
    p.user = pipeline::keysSetByConfig(loaded);
    p.user.deskew = p.user.deskew || o.given("--deskew");
    p.user.vertical_correction = p.user.vertical_correction || o.given("--vertical-correction");
    if (!o.gnss_topic.empty()) o.output.gnss_json = gnssPriors(o, p.slam.gnss, p).dump();
    Progress progress(p.last - p.first, o.quiet);
    const pipeline::Hooks hooks{warn,
                                [&](std::size_t done, std::size_t) { progress.update(done); }};
    const pipeline::Result r = pipeline::run(p, *seq, hooks);
    progress.finish();
    nlohmann::ordered_json head;
    head["input"] = o.input;
    for (const auto& m : o.meta) head["meta"][m.substr(0, m.find('='))] = m.substr(m.find('=') + 1);
    head["config"] = nlohmann::ordered_json::parse(pipeline::configToJson(r.options.slam));
    o.output.run_json_head = head.dump();
    o.output.time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    pipeline::writeOutputs(o.out, r, o.output);
    if (!o.quiet)
        std::cerr << "ndtslam run: " << r.stats.scans << " scans, " << r.stats.keyframes
                  << " keyframes, " << std::fixed << std::setprecision(1)
                  << double(r.stats.scans) / o.output.time_s << " scans/s -> " << o.out << "\n";
    return 0;
}

}  // namespace

Action addRunCommand(CLI::App& app) {
    auto o = std::make_shared<RunOptions>();
    CLI::App* sub = app.add_subcommand(
        "run", "NDT odometry, pose graph and loop closure over a sequence of scans");
    o->cli = sub;
    sub->add_option("INPUT", o->input, "folder (KITTI layout or *.pcd/*.ply/*.bin) or ROS1 bag");
    sub->add_option("--topic", o->topic, "bag: PointCloud2 topic (default: the only one)");
    sub->add_option("--start-time", o->start_time,
                    "s after the first scan to start at (with --start: whichever is later)");
    sub->add_option("--duration", o->duration, "s of scans to process (default all)");
    sub->add_option(
        "--gnss-topic", o->gnss_topic,
        "bag: NavSatFix topic as position priors (covariance from the messages, Huber); "
        "outputs are then in local ENU");
    sub->add_option("--origin", o->origin,
                    "ENU origin lat,lon,h for --gnss-topic (default: the first fix)");
    sub->add_option("--out", o->out, "output folder");
    sub->add_option("--config", o->config,
                    "YAML file refining the mode's preset (nested keys as --print-config prints "
                    "them; docs/config.md)");
    sub->add_flag("--print-config", o->print_config,
                  "print the effective configuration as YAML and exit");
    sub->add_flag("--print-config-keys", o->print_config_keys,
                  "print every configuration key, its value in default and paper mode and its "
                  "meaning (tab-separated) and exit");
    sub->add_option("--mode", o->mode,
                    "paper (scan-to-scan, as the paper) | default (scan-to-map)");
    sub->add_option("--start", o->start, "first scan index (default 0)");
    sub->add_option("--count", o->count, "number of scans (default all)");
    sub->add_option("--threads", o->threads,
                    "threads (default 0: all cores; the result is the same for any number)");
    sub->add_option("--map-voxel", o->output.map_voxel, "voxel of the saved map.pcd in m")
        ->capture_default_str();
    sub->add_option("--map-max-voxels", o->output.map_max_voxels,
                    "voxels of map.pcd held at once; a larger map is built in several passes")
        ->capture_default_str();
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
                    "clockwise / counter-clockwise seen from above (KITTI's HDL-64E: cw)")
        ->check(CLI::IsMember({"off", "times", "cw", "ccw"}));
    sub->add_option(
        "--edge-model", o->edge_model,
        "information of odometry edges: paper (eq 8-10) | hessian (NDT Laplace) | fixed | "
        "geometry (eq 9's level, the scan's plane-Hessian shape)");
    sub->add_flag("--loops", o->loops,
                  "paper mode: close loops too (default mode does; the paper's graph has none)");
    sub->add_flag("--no-loops", o->no_loops, "default mode: no loop closure");
    sub->add_flag(
        "--remap-degenerate", o->remap_degenerate,
        "paper mode: keep the prediction along directions a scan leaves weak (default mode does)");
    sub->add_flag("--no-ground", o->no_ground,
                  "default mode: keep NDT's height, roll and pitch (no ground term from the road)");
    sub->add_flag("--remove-moving", o->remove_moving,
                  "drop points of vehicles that moved since the previous scan (within 40 m; all of "
                  "them while the ego barely moves); on in default mode, this turns it on in "
                  "paper mode");
    sub->add_flag("--keep-moving", o->keep_moving,
                  "default mode: match moving vehicles too (no moving-object filter)");
    sub->add_flag("--traffic", o->traffic,
                  "count vehicles around the ego per scan (moving / parked) into traffic.csv");
    sub->add_option("--traffic-radius", o->traffic_radius, "m around the ego for --traffic")
        ->capture_default_str();
    sub->add_option("--meta", o->meta,
                    "KEY=VALUE stored under run.json's \"meta\" (repeatable; batch keeps its input "
                    "hash there)");
    sub->add_flag("--quiet", o->quiet, "no progress or summary on stderr");
    return [o] { return runRun(*o); };
}

}  // namespace ndtslam::app
