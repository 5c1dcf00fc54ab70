#pragma once
// The parts of the Python module, each binding one area of the library.
#include <pybind11/pybind11.h>

#include <optional>
#include <string>

#include "ndtslam/pipeline/config_yaml.hpp"

namespace ndtslam::python {
void bindConfig(pybind11::module_& m);    // default_config, Config and its sections
void bindMatch(pybind11::module_& m);     // register
void bindPipeline(pybind11::module_& m);  // Odometry, run
void bindEval(pybind11::module_& m);      // evaluate
void bindUrban(pybind11::module_& m);     // urbanization
void bindSim(pybind11::module_& m);       // simulate

// The mode's preset, then `config` (a Config, a dict or a YAML text, or None) as run --config
// reads it; Errors name "config" and the key.
pipeline::LoadedConfig loadConfig(const std::optional<std::string>& mode, const pybind11::object& config);
}  // namespace ndtslam::python
