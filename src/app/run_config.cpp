#include "run_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "ndtslam/core/error.hpp"

namespace ndtslam::app {

namespace {

// One table of (key -> reader, writer) pairs so that printing and parsing cannot drift apart.
struct Field {
    std::function<void(const YAML::Node&)> read;
    std::function<void(YAML::Emitter&)> write;
};

template <typename T>
Field scalar(T& ref) {
    return {[&ref](const YAML::Node& n) { ref = n.as<T>(); },
            [&ref](YAML::Emitter& e) { e << ref; }};
}

Field doubles(std::vector<double>& ref) {
    return {[&ref](const YAML::Node& n) {
                ref = n.as<std::vector<double>>();
                if (ref.empty()) throw YAML::Exception(n.Mark(), "needs at least one value");
            },
            [&ref](YAML::Emitter& e) { e << YAML::Flow << ref; }};
}

std::vector<std::pair<std::string, Field>> fields(graph::SlamConfig& c) {
    odometry::OdometryConfig& o = c.odometry;
    std::vector<std::pair<std::string, Field>> f;
    f.push_back({"mode", {[&o, &c](const YAML::Node& n) {
                              const odometry::Mode m = odometry::modeFromString(n.as<std::string>());
                              if (m != o.mode) {  // a mode brings its preset; later keys refine it
                                  const uncertainty::PaperModelConfig paper = o.paper;
                                  switchMode(c, m);
                                  o.paper = paper;
                              }
                          },
                          [&o](YAML::Emitter& e) { e << odometry::toString(o.mode); }}});
    f.push_back({"min_range", scalar(o.min_range)});
    f.push_back({"max_range", scalar(o.max_range)});
    f.push_back({"remove_ego", scalar(o.remove_ego)});
    f.push_back({"ego_box_half", {[&o](const YAML::Node& n) {
                                      const auto v = n.as<std::vector<double>>();
                                      if (v.size() != 3) throw YAML::Exception(n.Mark(), "needs 3 values");
                                      o.ego_box_half = Eigen::Vector3d(v[0], v[1], v[2]);
                                  },
                                  [&o](YAML::Emitter& e) {
                                      e << YAML::Flow << std::vector<double>{o.ego_box_half.x(), o.ego_box_half.y(), o.ego_box_half.z()};
                                  }}});
    f.push_back({"voxel", scalar(o.voxel)});
    f.push_back({"vertical_correction_deg", scalar(o.vertical_correction_deg)});
    f.push_back({"deskew", {[&o](const YAML::Node& n) {
                                const std::string s = n.as<std::string>();
                                if (s == "off") o.deskew_azimuth = 0;
                                else if (s == "cw") o.deskew_azimuth = -1;
                                else if (s == "ccw") o.deskew_azimuth = 1;
                                else throw YAML::Exception(n.Mark(), "expected off, cw or ccw");
                            },
                            [&o](YAML::Emitter& e) {
                                e << (o.deskew_azimuth == 0 ? "off" : o.deskew_azimuth < 0 ? "cw" : "ccw");
                            }}});
    f.push_back({"deskew_times", scalar(o.deskew_times)});
    f.push_back({"resolutions", doubles(o.resolutions)});
    f.push_back({"first_resolutions", doubles(o.first_resolutions)});
    f.push_back({"coarse_stride", scalar(o.coarse_stride)});
    f.push_back({"reinit_min_matched", scalar(o.reinit_min_matched)});
    f.push_back({"remove_moving", scalar(o.remove_moving)});
    f.push_back({"remap_degenerate", scalar(o.remap_degenerate)});
    f.push_back({"degenerate_ratio_t", scalar(o.degenerate.t)});
    f.push_back({"degenerate_ratio_r", scalar(o.degenerate.r)});
    f.push_back({"min_points", scalar(o.min_points)});
    f.push_back({"neighbors", {[&o](const YAML::Node& n) { o.ndt.neighbors = ndt::neighborSearchFromString(n.as<std::string>()); },
                               [&o](YAML::Emitter& e) { e << ndt::toString(o.ndt.neighbors); }}});
    f.push_back({"transformation_epsilon", scalar(o.ndt.transformation_epsilon)});
    f.push_back({"step_size", scalar(o.ndt.step_size)});
    f.push_back({"max_iterations", scalar(o.ndt.max_iterations)});
    f.push_back({"outlier_ratio", scalar(o.ndt.outlier_ratio)});
    f.push_back({"min_points_per_cell", scalar(o.ndt.min_points_per_cell)});
    f.push_back({"min_eigen_ratio", scalar(o.ndt.min_eigen_ratio)});
    f.push_back({"num_threads", scalar(o.ndt.num_threads)});
    f.push_back({"residual_max_points", scalar(o.ndt.residual_max_points)});
    f.push_back({"keyframe_distance", scalar(o.keyframe_distance)});
    f.push_back({"keyframe_angle_deg", scalar(o.keyframe_angle_deg)});
    f.push_back({"local_map_keyframes", scalar(o.local_map_keyframes)});
    f.push_back({"map_voxel", scalar(o.map_voxel)});
    f.push_back({"ground", scalar(o.ground.enabled)});
    f.push_back({"ground_cell", scalar(o.ground.cell)});
    f.push_back({"ground_band", scalar(o.ground.band)});
    f.push_back({"ground_max_rms", scalar(o.ground.max_rms)});
    f.push_back({"ground_gate", scalar(o.ground.gate)});
    f.push_back({"ground_min_matches", scalar(o.ground.min_matches)});
    f.push_back({"ndt_ground_band", scalar(o.ground.ndt_ground_band)});
    f.push_back({"ndt_ground_stride", scalar(o.ground.ndt_ground_stride)});
    f.push_back({"C_t", scalar(o.paper.C_t)});
    f.push_back({"C_N", scalar(o.paper.C_N)});
    f.push_back({"C_p", scalar(o.paper.C_p)});
    f.push_back({"C_r", scalar(o.paper.C_r)});
    f.push_back({"machine_time", scalar(o.paper.machine_time)});
    f.push_back({"edge_model", {[&c](const YAML::Node& n) { c.edge_model = graph::edgeModelFromString(n.as<std::string>()); },
                                [&c](YAML::Emitter& e) { e << graph::toString(c.edge_model); }}});
    f.push_back({"hessian_scale", scalar(c.hessian_scale)});
    f.push_back({"fixed_sigma_t", scalar(c.fixed_sigma_t)});
    f.push_back({"fixed_sigma_r_deg", scalar(c.fixed_sigma_r_deg)});
    f.push_back({"optimize_every", scalar(c.optimize_every)});
    f.push_back({"radius95_scale", scalar(c.radius95_scale)});
    f.push_back({"radius95_per_m", scalar(c.radius95_per_m)});
    f.push_back({"radius95_floor_m", scalar(c.radius95_floor_m)});
    f.push_back({"radius95_moving_gain", scalar(c.radius95_moving_gain)});
    f.push_back({"loops", scalar(c.loop.enabled)});
    f.push_back({"loop_min_travel", scalar(c.loop.min_travel)});
    f.push_back({"loop_max_distance", scalar(c.loop.max_distance)});
    f.push_back({"loop_max_residual", scalar(c.loop.max_residual)});
    f.push_back({"loop_min_matched", scalar(c.loop.min_matched)});
    f.push_back({"loop_attempt_spacing", scalar(c.loop.attempt_spacing)});
    f.push_back({"loop_resolutions", doubles(c.loop.resolutions)});
    f.push_back({"gnss_sigma_horizontal", scalar(c.gnss.sigma_horizontal)});
    f.push_back({"gnss_sigma_vertical", scalar(c.gnss.sigma_vertical)});
    f.push_back({"gnss_max_gap", scalar(c.gnss.max_gap)});
    f.push_back({"gnss_min_spread", scalar(c.gnss.min_spread)});
    f.push_back({"gnss_up_sigma_deg", scalar(c.gnss.up_sigma_deg)});
    return f;
}

}  // namespace

void switchMode(graph::SlamConfig& c, odometry::Mode m) {
    const int threads = c.odometry.ndt.num_threads;
    const graph::SlamConfig preset = graph::SlamConfig::forMode(m);
    c.odometry = preset.odometry;
    c.odometry.ndt.num_threads = threads;
    c.radius95_scale = preset.radius95_scale;
    c.radius95_per_m = preset.radius95_per_m;
    c.radius95_floor_m = preset.radius95_floor_m;
    c.radius95_moving_gain = preset.radius95_moving_gain;
    c.loop.enabled = preset.loop.enabled;
}

std::string configToYaml(const graph::SlamConfig& config) {
    graph::SlamConfig c = config;
    YAML::Emitter e;
    e.SetDoublePrecision(10);
    e << YAML::BeginMap;
    for (auto& [key, field] : fields(c)) {
        e << YAML::Key << key << YAML::Value;
        field.write(e);
    }
    e << YAML::EndMap;
    return std::string(e.c_str()) + "\n";
}

void applyYamlConfig(const std::string& path, graph::SlamConfig& config) {
    std::ifstream probe(path);
    if (!probe) throw Error(path, "cannot open config file");
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::Exception& ex) {
        throw Error(path, std::string("not valid YAML: ") + ex.what());
    }
    applyYamlNode(root, path, config);
}

void applyYamlNode(const YAML::Node& root, const std::string& path, graph::SlamConfig& config) {
    if (root.IsNull()) return;  // empty file: defaults
    if (!root.IsMap()) throw Error(path, "expected a map of key: value");
    auto table = fields(config);
    // `mode` first: it resets the other fields to its preset.
    if (root["mode"]) {
        try {
            table.front().second.read(root["mode"]);
        } catch (const YAML::Exception& ex) {
            throw Error(path, "key 'mode': " + std::string(ex.what()));
        }
    }
    for (const auto& kv : root) {
        // A key that is not a plain name (a list or map used as key: found by fuzzing).
        if (!kv.first.IsScalar()) throw Error(path, "keys must be plain names (see ndtslam run --print-config)");
        const std::string key = kv.first.Scalar();
        if (key == "mode") continue;
        auto it = std::find_if(table.begin(), table.end(), [&](const auto& p) { return p.first == key; });
        if (it == table.end()) throw Error(path, "unknown key '" + key + "' (see ndtslam run --print-config)");
        try {
            it->second.read(kv.second);
        } catch (const YAML::Exception& ex) {
            throw Error(path, "key '" + key + "': bad value (" + ex.msg + ")");
        } catch (const Error& ex) {
            throw Error(path, "key '" + key + "': " + ex.problem());
        }
    }
}

}  // namespace ndtslam::app

namespace ndtslam::app {

namespace {
nlohmann::ordered_json toJson(const YAML::Node& n) {
    if (n.IsSequence()) {
        nlohmann::ordered_json a = nlohmann::ordered_json::array();
        for (const auto& x : n) a.push_back(toJson(x));
        return a;
    }
    if (n.IsMap()) {
        nlohmann::ordered_json o = nlohmann::ordered_json::object();
        for (const auto& kv : n) o[kv.first.as<std::string>()] = toJson(kv.second);
        return o;
    }
    const std::string s = n.as<std::string>();
    if (s == "true" || s == "false") return s == "true";
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() && *end == '\0') return v;
    return s;
}
}  // namespace

std::string configToJson(const graph::SlamConfig& config) {
    return toJson(YAML::Load(configToYaml(config))).dump();
}

void validateConfig(const graph::SlamConfig& c, const std::string& source) {
    const odometry::OdometryConfig& o = c.odometry;
    auto need = [&](bool ok, const char* field, const char* rule) {
        if (!ok) throw Error(source.empty() ? std::string(field) : source + ": " + field, rule);
    };
    need(o.min_range >= 0.0 && o.max_range > o.min_range, "min_range/max_range", "need 0 <= min_range < max_range");
    need(o.voxel >= 0.0, "voxel", "must be >= 0 (0 = off)");
    need(o.map_voxel > 0.0, "map_voxel", "must be positive metres");
    need(o.keyframe_distance >= 0.0 && o.keyframe_angle_deg >= 0.0, "keyframe_distance/keyframe_angle_deg", "must be >= 0");
    need(o.local_map_keyframes >= 1, "local_map_keyframes", "must be at least 1");
    need(o.reinit_min_matched >= 0.0 && o.reinit_min_matched <= 1.0, "reinit_min_matched", "must be in [0, 1]");
    need(!o.resolutions.empty() && !o.first_resolutions.empty(), "resolutions", "must not be empty");
    need(o.coarse_stride >= 1, "coarse_stride", "must be at least 1");
    need(o.ndt.num_threads >= 0, "num_threads", "must be at least 1 (or 0 for all cores)");
    for (double r : o.resolutions) need(r > 0.0, "resolutions", "values must be positive metres");
    for (double r : o.first_resolutions) need(r > 0.0, "first_resolutions", "values must be positive metres");
    need(o.ndt.transformation_epsilon > 0.0, "transformation_epsilon", "must be positive");
    need(o.ndt.step_size > 0.0, "step_size", "must be positive");
    need(o.ndt.max_iterations >= 1, "max_iterations", "must be at least 1");
    need(o.paper.C_p > 0.0 && o.paper.C_r > 0.0 && o.paper.C_t >= 0.0 && o.paper.C_N >= 0.0, "C_p/C_r/C_t/C_N",
         "C_p and C_r must be positive, C_t and C_N >= 0");
    need(c.radius95_scale > 0.0, "radius95_scale", "must be positive");
    need(o.ground.cell > 0.0 && o.ground.band > 0.0 && o.ground.max_rms > 0.0 && o.ground.gate > 0.0,
         "ground_cell/ground_band/ground_max_rms/ground_gate", "must be positive metres");
    need(o.ground.min_matches >= 3, "ground_min_matches", "must be at least 3");
    need(o.ground.ndt_ground_band >= 0.0, "ndt_ground_band", "must be metres >= 0 (0 = the ground stays in NDT)");
    need(o.ground.ndt_ground_stride >= 1, "ndt_ground_stride", "must be at least 1 (1 = every ground point)");
    need(c.radius95_per_m >= 0.0 && c.radius95_floor_m >= 0.0, "radius95_per_m/radius95_floor_m", "must be >= 0");
    need(std::abs(c.radius95_moving_gain) <= 5.0, "radius95_moving_gain", "must be within [-5, 5] (per moving vehicle)");
    need(o.degenerate.t >= 0.0 && o.degenerate.t < 1.0 && o.degenerate.r >= 0.0 && o.degenerate.r < 1.0,
         "degenerate_ratio_t/degenerate_ratio_r", "must be in [0, 1)");
    need(o.min_points >= 0, "min_points", "must be >= 0");
    need(c.optimize_every >= 0, "optimize_every", "must be >= 0");
    need(c.loop.min_travel >= 0.0 && c.loop.max_distance > 0.0, "loop_min_travel/loop_max_distance", "must be >= 0 / positive");
    need(c.gnss.sigma_horizontal > 0.0 && c.gnss.sigma_vertical > 0.0, "gnss_sigma_horizontal/gnss_sigma_vertical",
         "must be positive metres");
    need(c.gnss.max_gap > 0.0 && c.gnss.min_spread >= 0.0 && c.gnss.up_sigma_deg > 0.0,
         "gnss_max_gap/gnss_min_spread/gnss_up_sigma_deg", "must be positive");
}

std::set<std::string> yamlKeys(const std::string& path) {
    std::set<std::string> keys;
    if (path.empty()) return keys;
    // applyYamlConfig has read and checked the file before this is asked.
    const YAML::Node root = YAML::LoadFile(path);
    if (root.IsMap())
        for (const auto& kv : root) keys.insert(kv.first.as<std::string>());
    return keys;
}

}  // namespace ndtslam::app
