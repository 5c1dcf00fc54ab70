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
    Drive(const sim::ScenarioConfig& c, bool point_times)
        : scenario_(std::make_unique<sim::Scenario>(sim::makeScenario(c))),
          lidar_(std::make_unique<sim::LidarSimulator>(*scenario_)),
          point_times_(point_times) {}
    py::tuple next() {
        if (k_ >= scenario_->scans()) throw py::stop_iteration();
        PointCloud scan;
        {
            py::gil_scoped_release unlocked;
            scan = point_times_ ? lidar_->timedScan(k_) : lidar_->scan(k_);
        }
        const double t = scenario_->scanTime(k_++);
        const py::array_t<double> points = arrayFromCloud(scan), pose = arrayFromPose(scenario_->lidarPose(t));
        if (!point_times_) return py::make_tuple(t, points, pose);
        py::array_t<double> times(py::ssize_t(scan.size()));
        auto w = times.mutable_unchecked<1>();
        for (std::size_t i = 0; i < scan.size(); ++i) w(py::ssize_t(i)) = scan.time[i];
        return py::make_tuple(t, points, pose, times);
    }
    int size() const { return scenario_->scans(); }

  private:
    std::unique_ptr<sim::Scenario> scenario_;
    std::unique_ptr<sim::LidarSimulator> lidar_;
    bool point_times_;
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
        [](const std::string& scenario, std::uint64_t seed, const std::optional<double>& duration, const std::string& lidar,
           bool point_times) { return Drive(scenarioConfig(scenario, seed, duration, lidar), point_times); },
        py::arg("scenario"), py::arg("seed") = 1, py::arg("duration") = py::none(), py::arg("lidar") = "",
        py::arg("point_times") = false,
        R"(One of the paper's six scenarios (or kitti-residential) as `ndtslam simulate` casts it:
the same scans for the same scenario, seed and duration. The ground truth pose is the
sensor's in the simulated world (gt.tum). lidar: hdl32e | hdl64e | vlp16 | os1-64 (default:
the scenario's). point_times: also yield each point's time in s from the scan's, as the
simulated bag's PointCloud2 has it: (t, points, pose, point_times), which run() and
Odometry.register_frame(timestamps=) deskew with.)");
}

}  // namespace ndtslam::python
