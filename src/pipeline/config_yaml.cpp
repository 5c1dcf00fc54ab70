#include "ndtslam/pipeline/config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "config_fields.hpp"
#include "ndtslam/core/error.hpp"

namespace ndtslam::pipeline {

using detail::Field;
using detail::Fields;

namespace {

const char* kSeeKeys = " (see ndtslam run --print-config)";

bool isSection(const Fields& table, const std::string& key) {
    return std::any_of(table.begin(), table.end(),
                       [&](const Field& f) { return f.key.rfind(key + ".", 0) == 0; });
}

void readValue(const Field& field, const YAML::Node& value, const std::string& where) {
    try {
        field.read(value);
    } catch (const YAML::Exception& ex) {
        throw Error(where, "key '" + field.key + "': bad value (" + ex.msg + ")");
    } catch (const Error& ex) {
        throw Error(where, "key '" + field.key + "': " + ex.problem());
    }
}

void readMap(const YAML::Node& map, const std::string& prefix, const Fields& table,
             const std::string& where, std::set<std::string>& keys) {
    for (const auto& kv : map) {
        // A list or map used as a key (found by fuzzing).
        if (!kv.first.IsScalar())
            throw Error(where, std::string("keys must be plain names") + kSeeKeys);
        const std::string name = kv.first.Scalar();
        if (prefix.empty() && name == "mode") continue;  // read first: it chose the preset
        const std::string key = prefix + name;
        const auto it =
            std::find_if(table.begin(), table.end(), [&](const Field& f) { return f.key == key; });
        if (it != table.end()) {
            readValue(*it, kv.second, where);
            keys.insert(key);
        } else if (isSection(table, key)) {
            if (!kv.second.IsMap())
                throw Error(where, "key '" + key + "': expected a map of its keys" + kSeeKeys);
            readMap(kv.second, key + ".", table, where, keys);
        } else {
            const std::string moved = prefix.empty() ? detail::movedKey(name, table) : "";
            if (!moved.empty())
                throw Error(where, "key '" + name + "' is now '" + moved +
                                       "' (keys nest by module, as the structs do; see ndtslam "
                                       "run --print-config)");
            throw Error(where, "unknown key '" + key + "'" + kSeeKeys);
        }
    }
}

std::optional<odometry::Mode> yamlMode(const YAML::Node& root, const std::string& where) {
    if (!root.IsMap() || !root["mode"]) return std::nullopt;
    try {
        return odometry::modeFromString(root["mode"].as<std::string>());
    } catch (const YAML::Exception& ex) {
        throw Error(where, "key 'mode': bad value (" + ex.msg + ")");
    } catch (const Error& ex) {
        throw Error(where, "key 'mode': " + ex.problem());
    }
}

// Writes the fields as nested maps; a section's keys must be contiguous in the table.
void emitNested(YAML::Emitter& e, const Fields& table) {
    std::vector<std::string> open;  // the sections currently open, outermost first
    std::set<std::string> closed;   // dotted paths of sections already written
    auto joined = [](const std::vector<std::string>& parts, std::size_t n) {
        std::string s;
        for (std::size_t k = 0; k < n; ++k) s += (k ? "." : "") + parts[k];
        return s;
    };
    for (const Field& f : table) {
        std::vector<std::string> path;
        std::stringstream ss(f.key);
        for (std::string part; std::getline(ss, part, '.');) path.push_back(part);
        std::size_t common = 0;
        while (common < open.size() && common + 1 < path.size() && open[common] == path[common])
            ++common;
        for (; open.size() > common; open.pop_back()) {
            closed.insert(joined(open, open.size()));
            e << YAML::EndMap;
        }
        for (std::size_t k = common; k + 1 < path.size(); ++k) {
            if (closed.count(joined(path, k + 1)))
                throw std::logic_error("config key table: section " + joined(path, k + 1) +
                                       " is split");
            e << YAML::Key << path[k] << YAML::Value << YAML::BeginMap;
            open.push_back(path[k]);
        }
        e << YAML::Key << path.back() << YAML::Value;
        f.write(e);
    }
    for (; !open.empty(); open.pop_back()) e << YAML::EndMap;
}

std::string valueText(const Field& f) {
    YAML::Emitter e;
    e.SetDoublePrecision(10);
    f.write(e);
    return e.c_str();
}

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
    // Integers stay integers, so that the JSON reads back as the YAML does (an int key).
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (end != s.c_str() && *end == '\0') return i;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() && *end == '\0') return v;
    return s;
}

}  // namespace

LoadedConfig configFromYaml(const std::string& text, const std::string& where,
                            std::optional<odometry::Mode> mode) {
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::Exception& ex) {
        throw Error(where, std::string("not valid YAML: ") + ex.what());
    }
    if (!root.IsNull() && !root.IsMap()) throw Error(where, "expected a map of key: value");
    LoadedConfig out;
    const std::optional<odometry::Mode> in_file = yamlMode(root, where);
    if (in_file) out.keys.insert("mode");
    out.config =
        graph::SlamConfig::forMode(mode.value_or(in_file.value_or(odometry::Mode::Default)));
    if (root.IsMap()) readMap(root, "", detail::fields(out.config), where, out.keys);
    return out;
}

LoadedConfig loadConfigFile(const std::string& path, std::optional<odometry::Mode> mode) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open config file");
    std::stringstream text;
    text << f.rdbuf();
    if (f.bad()) throw Error(path, "cannot read config file");
    return configFromYaml(text.str(), path, mode);
}

std::string configToYaml(const graph::SlamConfig& config) {
    graph::SlamConfig c = config;
    YAML::Emitter e;
    e.SetDoublePrecision(10);
    e << YAML::BeginMap << YAML::Key << "mode" << YAML::Value
      << odometry::toString(c.odometry.mode);
    emitNested(e, detail::fields(c));
    e << YAML::EndMap;
    return std::string(e.c_str()) + "\n";
}

void resolveThreads(LoadedConfig& loaded, std::optional<int> threads) {
    int& n = loaded.config.odometry.ndt.num_threads;
    if (threads) n = *threads;
    else if (!loaded.keys.count("odometry.ndt.num_threads")) n = 0;
    if (n == 0) n = int(std::max(1u, std::thread::hardware_concurrency()));
}

odometry::UserSet keysSetByConfig(const LoadedConfig& loaded) {
    const auto& k = loaded.keys;
    return {k.count("odometry.deskew_azimuth") > 0, k.count("odometry.vertical_correction_deg") > 0,
            k.count("odometry.max_range") > 0};
}

std::string configToJson(const graph::SlamConfig& config) {
    return toJson(YAML::Load(configToYaml(config))).dump();
}

std::vector<ConfigKey> configKeys() {
    graph::SlamConfig def = graph::SlamConfig::forMode(odometry::Mode::Default);
    graph::SlamConfig paper = graph::SlamConfig::forMode(odometry::Mode::Paper);
    const Fields d = detail::fields(def), p = detail::fields(paper);
    std::vector<ConfigKey> keys = {
        {"mode", "default", "paper", "the preset the other keys refine (read first)", "str"}};
    for (std::size_t k = 0; k < d.size(); ++k)
        keys.push_back({d[k].key, valueText(d[k]), valueText(p[k]), d[k].meaning, d[k].type});
    return keys;
}

}  // namespace ndtslam::pipeline
