#pragma once
// The run configuration as YAML: what `ndtslam run --config` reads, `--print-config` prints,
// batch manifests embed and run.json records. Keys nest as the structs do, with the field
// names: `odometry.ndt.step_size` is graph::SlamConfig::odometry.ndt.step_size. One table of
// keys serves printing, parsing and the reference (configKeys), so they cannot drift apart.
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ndtslam/graph/slam.hpp"
#include "ndtslam/odometry/sensor.hpp"

namespace ndtslam::pipeline {

struct LoadedConfig {
    graph::SlamConfig config;
    std::set<std::string> keys;  // the dotted keys the YAML set (`mode` included)
};

// The preset of `mode` (or, when not given, of the YAML's `mode` key, else default mode), then
// every other key of `text`. Unknown keys, keys of the earlier flat layout (the message names
// the nested key) and bad values are Errors naming `where` and the key. Values are not range
// checked: see validateConfig.
LoadedConfig configFromYaml(const std::string& text, const std::string& where,
                            std::optional<odometry::Mode> mode = std::nullopt);
// The same from a file; Error naming it when it cannot be read or is not YAML.
LoadedConfig loadConfigFile(const std::string& path,
                            std::optional<odometry::Mode> mode = std::nullopt);

// The worker threads of a run: `threads` when given, else the configuration's
// odometry.ndt.num_threads when it sets the key, else 0; 0 means every core. The result is the
// same for any number.
void resolveThreads(LoadedConfig& loaded, std::optional<int> threads = std::nullopt);
// The keys a sensor preset would set that the configuration sets itself (they win over it).
odometry::UserSet keysSetByConfig(const LoadedConfig& loaded);

// Every key with its value, nested; configFromYaml reads it back to the same config.
std::string configToYaml(const graph::SlamConfig& config);
// The same as a JSON object text (run.json's "config").
std::string configToJson(const graph::SlamConfig& config);

// Throws Error naming the key for a value out of its range; `source` is the config file, or ""
// when the values came from flags only.
void validateConfig(const graph::SlamConfig& config, const std::string& source);

// The reference: each key with its value in default and paper mode, what it means and its
// type (bool | int | float | str | list[float]).
struct ConfigKey {
    std::string key, default_value, paper_value, meaning, type;
};
std::vector<ConfigKey> configKeys();

}  // namespace ndtslam::pipeline
