#pragma once
#include <set>
#include <string>

#include "ndtslam/graph/slam.hpp"

namespace ndtslam::app {

// Switches to mode m's preset (graph::SlamConfig::forMode: odometry and 95 % radius scale),
// keeping the thread count, which is not part of a mode. Later settings refine it.
void switchMode(graph::SlamConfig& config, odometry::Mode m);

// The effective `ndtslam run` configuration as YAML (what --print-config shows and what
// --config reads back: one source of truth for every default).
std::string configToYaml(const graph::SlamConfig& config);

// Overrides fields from a YAML file; unknown keys and bad values are errors naming the file
// and the key.
void applyYamlConfig(const std::string& path, graph::SlamConfig& config);
}  // namespace ndtslam::app

namespace YAML {
class Node;
}

namespace ndtslam::app {
// The same from a parsed map; errors name `where`.
void applyYamlNode(const YAML::Node& map, const std::string& where, graph::SlamConfig& config);

// The same configuration as a JSON object text (for run.json).
std::string configToJson(const graph::SlamConfig& config);

// Throws Error naming the field (as in the YAML) for a value out of its range; `source` is the
// config file or "" when the values came from flags only.
void validateConfig(const graph::SlamConfig& config, const std::string& source);

// The top-level keys the YAML file at `path` sets (none for "").
std::set<std::string> yamlKeys(const std::string& path);

}  // namespace ndtslam::app
