// The run configuration from Python: a dict, a YAML text or a Config object (config.py, built
// here from the library's key table), read as `run --config` reads a file.
#include <pybind11/eval.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "config_py.hpp"
#include "convert.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

namespace ndtslam::python {

pipeline::LoadedConfig loadConfig(const std::optional<std::string>& mode, const py::object& config) {
    py::object given = config;
    if (py::hasattr(config, "to_dict") && !py::isinstance<py::dict>(config)) given = config.attr("to_dict")();
    std::string text;
    if (py::isinstance<py::dict>(given)) text = py::module_::import("json").attr("dumps")(given).cast<std::string>();
    else if (py::isinstance<py::str>(given)) text = given.cast<std::string>();
    else if (!given.is_none()) throw py::value_error("config: expected a Config, a dict, a YAML text or None");
    std::optional<odometry::Mode> m;
    if (mode) m = odometry::modeFromString(*mode);
    return pipeline::configFromYaml(text, "config", m);
}

namespace {

// Every key, as run --print-config prints it: the worker threads resolved as a run would.
py::object configAsDict(pipeline::LoadedConfig loaded) {
    pipeline::resolveThreads(loaded);
    return py::module_::import("json").attr("loads")(pipeline::configToJson(loaded.config));
}

void bindConfigTable(py::module_& m) {
    m.def("_config_keys", [] {
        py::list out;
        for (const pipeline::ConfigKey& k : pipeline::configKeys())
            out.append(py::dict(py::arg("key") = k.key, py::arg("default") = k.default_value,
                                py::arg("paper") = k.paper_value, py::arg("meaning") = k.meaning,
                                py::arg("type") = k.type));
        return out;
    });
    m.def(
        "_resolve_config",
        [](const py::object& config, const std::optional<std::string>& mode) {
            return configAsDict(loadConfig(mode, config));
        },
        py::arg("config"), py::arg("mode") = py::none());
}

}  // namespace

void bindConfig(py::module_& m) {
    bindConfigTable(m);
    m.def(
        "default_config",
        [](const std::string& mode) { return configAsDict(loadConfig(mode, py::none())); },
        py::arg("mode") = "default",
        "Every configuration key of `mode` (default | paper) with its value, nested as run --config's YAML: "
        "change it and hand it to run() or Odometry() as config. Config.preset(mode) is the same as classes.");
    py::exec(kConfigPy, m.attr("__dict__"));
}

}  // namespace ndtslam::python
