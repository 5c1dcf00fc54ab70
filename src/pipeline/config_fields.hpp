#pragma once
// The table behind config_yaml.hpp: one entry per key, with its reader, writer and meaning.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

#include "ndtslam/graph/slam.hpp"

namespace ndtslam::pipeline::detail {

struct Field {
    std::string key;  // dotted path, as the structs nest
    std::string meaning;
    std::string type;  // bool | int | float | str | list[float]: what a binding declares
    std::function<void(const YAML::Node&)> read;  // throws YAML::Exception or Error
    std::function<void(YAML::Emitter&)> write;
};
using Fields = std::vector<Field>;

// The keys of `config`, bound to its fields, in print order: the keys of one section are
// contiguous. `mode` is not among them (it selects the preset the others refine).
Fields fields(graph::SlamConfig& config);

// The nested key a key of the earlier flat layout is now ("" when `flat` was none).
std::string movedKey(const std::string& flat, const Fields& table);

}  // namespace ndtslam::pipeline::detail
