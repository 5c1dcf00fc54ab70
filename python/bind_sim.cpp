// ndtslam.simulate: the simulator's drive as an iterator of (time, points, true pose), the
// scans `ndtslam simulate` writes.
#include <pybind11/stl.h>

#include <cmath>
#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/scenario.hpp"
#include "ndtslam/sim/sensor_model.hpp"

namespace ndtslam::python {

namespace {

// The scenario and its caster; next() casts one scan (the Python lock released).
class Drive {
  public:
    explicit Drive(const sim::ScenarioConfig& c)
        : scenario_(std::make_unique<sim::Scenario>(sim::makeScenario(c))),
          lidar_(std::make_unique<sim::LidarSimulator>(*scenario_)) {}
    py::tuple next() {
        if (k_ >= scenario_->scans()) throw py::stop_iteration();
        PointCloud scan;
        {
            py::gil_scoped_release unlocked;
            scan = lidar_->scan(k_);
        }
        const double t = scenario_->scanTime(k_++);
        return py::make_tuple(t, arrayFromCloud(scan), arrayFromPose(scenario_->lidarPose(t)));
    }
    int size() const { return scenario_->scans(); }

  private:
    std::unique_ptr<sim::Scenario> scenario_;
    std::unique_ptr<sim::LidarSimulator> lidar_;
    int k_ = 0;
};

sim::ScenarioConfig scenarioConfig(const std::string& scenario, std::uint64_t seed, const std::optional<double>& duration,
                                   const std::string& lidar) {
    sim::ScenarioConfig c = sim::scenarioPreset(scenario);
    c.seed = seed;
    if (duration) sim::setDuration(c, *duration, "duration");
    if (!lidar.empty()) c.lidar = sim::lidarPreset(lidar);
    return c;
}

}  // namespace

void bindSim(py::module_& m) {
    py::class_<Drive>(m, "SimulatedDrive", "Iterates over (t, points N x 3, true 4 x 4 sensor pose) of a simulated drive.")
        .def("__iter__", [](Drive& d) -> Drive& { return d; }, py::return_value_policy::reference_internal)
        .def("__next__", &Drive::next)
        .def("__len__", &Drive::size);
    m.def(
        "simulate",
        [](const std::string& scenario, std::uint64_t seed, const std::optional<double>& duration, const std::string& lidar) {
            return Drive(scenarioConfig(scenario, seed, duration, lidar));
        },
        py::arg("scenario"), py::arg("seed") = 1, py::arg("duration") = py::none(), py::arg("lidar") = "",
        R"(One of the paper's six scenarios (or kitti-residential) as `ndtslam simulate` casts it:
the same scans for the same scenario, seed and duration. The ground truth pose is the
sensor's in the simulated world (gt.tum). lidar: hdl32e | hdl64e | vlp16 | os1-64 (default:
the scenario's).)");
}

}  // namespace ndtslam::python
