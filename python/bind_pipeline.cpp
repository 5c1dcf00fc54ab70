// ndtslam.Odometry (a scan at a time, as KISS-ICP's pipeline) and ndtslam.run (a whole
// sequence, as `ndtslam run`), over pipeline::Pipeline and pipeline::run.
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "ndtslam/pipeline/pipeline.hpp"

namespace ndtslam::python {

namespace {

// The run configuration as `run --config` reads it (loadConfig). All cores unless the config
// names them, as the CLI does (the result is the same for any number).
pipeline::Options options(const std::optional<std::string>& mode, const py::object& config, const std::string& sensor) {
    pipeline::LoadedConfig loaded = loadConfig(mode, config);
    pipeline::resolveThreads(loaded);
    pipeline::validateConfig(loaded.config, "config");
    pipeline::Options o;
    o.slam = loaded.config;
    o.sensor = sensor;
    o.user = pipeline::keysSetByConfig(loaded);
    return o;
}

// reliability.csv as a dict of columns (numpy arrays), its header's names.
py::dict reliabilityColumns(const std::vector<io::ReliabilityRow>& rows) {
    py::dict d;
    auto column = [&](const char* name, auto get) {
        py::array_t<double> a(py::ssize_t(rows.size()));
        auto w = a.mutable_unchecked<1>();
        for (std::size_t i = 0; i < rows.size(); ++i) w(py::ssize_t(i)) = double(get(rows[i]));
        d[name] = a;
    };
    using Row = io::ReliabilityRow;
    column("t", [](const Row& r) { return r.t; });
    column("U", [](const Row& r) { return r.U; });
    column("reliability_m", [](const Row& r) { return r.reliability_m; });
    column("radius95_m", [](const Row& r) { return r.radius95_m; });
    column("iterations", [](const Row& r) { return r.iterations; });
    column("converged", [](const Row& r) { return r.converged; });
    column("matched_fraction", [](const Row& r) { return r.matched_fraction; });
    column("degenerate", [](const Row& r) { return r.degenerate; });
    column("distance_m", [](const Row& r) { return r.distance_m; });
    column("moving_objects", [](const Row& r) { return r.moving_objects; });
    column("reliable", [](const Row& r) { return r.reliable; });
    column("inlier_fraction", [](const Row& r) { return r.inlier_fraction; });
    column("median_residual_m", [](const Row& r) { return r.median_residual_m; });
    column("keyframe", [](const Row& r) { return r.keyframe; });
    return d;
}

struct RunResult {
    std::shared_ptr<pipeline::Result> r;
    std::vector<std::string> warnings;
    std::optional<py::array_t<double>> map;  // built on first use
};

void bindRunResult(py::module_& m) {
    py::class_<RunResult>(m, "RunResult", "What `ndtslam run` writes, as arrays.")
        .def_property_readonly("times", [](const RunResult& x) {
            py::array_t<double> a(py::ssize_t(x.r->steps.size()));
            auto w = a.mutable_unchecked<1>();
            for (std::size_t i = 0; i < x.r->steps.size(); ++i) w(py::ssize_t(i)) = x.r->steps[i].t;
            return a;
        })
        .def_property_readonly("poses", [](const RunResult& x) { return arrayFromPoses(x.r->optimized); },
                               "N x 4 x 4: each scan's pose after the pose graph (trajectory.tum)")
        .def_property_readonly("odometry", [](const RunResult& x) { return arrayFromPoses(x.r->odometry); },
                               "N x 4 x 4: the chained odometry (odometry.tum)")
        .def_property_readonly("reliability", [](const RunResult& x) { return reliabilityColumns(x.r->reliability); },
                               "reliability.csv's columns by name")
        .def_property_readonly("sensor", [](const RunResult& x) { return x.r->sensor.preset; })
        .def_property_readonly("world_frame", [](const RunResult& x) { return x.r->world_frame; })
        .def_property_readonly("keyframes", [](const RunResult& x) { return x.r->stats.keyframes; })
        .def_property_readonly("unreliable_matches", [](const RunResult& x) { return x.r->stats.unreliable_matches; })
        .def_property_readonly("loops_accepted", [](const RunResult& x) { return x.r->stats.loops_accepted; })
        .def_property_readonly("warnings", [](const RunResult& x) { return x.warnings; })
        .def_property_readonly(
            "map",
            [](RunResult& x) {
                if (!x.map) x.map = arrayFromCloud(pipeline::mapCloud(*x.r));
                return *x.map;
            },
            "N x 3: the keyframe scans at their optimised poses as 0.2 m voxel centroids (map.pcd's points)");
}

// Scans from Python: arrays of points (0.1 s apart) or (t, points[, pose[, point_times]])
// tuples, as simulate() yields them.
std::unique_ptr<io::ScanSequence> scansFromPython(const py::handle& input) {
    std::vector<PointCloud> scans;
    std::vector<double> times;
    for (const py::handle item : input) {
        const bool timed = py::isinstance<py::tuple>(item) && py::len(item) >= 2;
        const std::string what = "scan " + std::to_string(scans.size());
        const bool point_times = timed && py::len(item) >= 4;
        scans.push_back(cloudFromArray(timed ? item[py::int_(1)] : item, what.c_str(),
                                       point_times ? py::object(item[py::int_(3)]) : py::object(py::none())));
        times.push_back(timed ? item[py::int_(0)].cast<double>() : (times.empty() ? 0.0 : times.back() + 0.1));
    }
    if (scans.empty()) throw py::value_error("input: no scans");
    return std::make_unique<io::MemorySequence>(std::move(scans), std::move(times));
}

RunResult runSequence(const py::object& input, const std::optional<std::string>& mode, const py::object& config,
                      const std::string& sensor, const std::optional<std::string>& out) {
    const pipeline::Options o = options(mode, config, sensor);
    const bool is_path = py::isinstance<py::str>(input);
    const std::string name = is_path ? input.cast<std::string>() : "scans";
    std::unique_ptr<io::ScanSequence> memory;
    if (!is_path) memory = scansFromPython(input);
    RunResult res;
    {
        py::gil_scoped_release unlocked;
        const auto seq = is_path ? onFile(name, [&] { return io::openScans(name); }) : std::move(memory);
        res.warnings = seq->warnings;
        const pipeline::Hooks hooks{[&](const std::string& w) { res.warnings.push_back(w); }, {}};
        res.r = std::make_shared<pipeline::Result>(pipeline::run(o, *seq, hooks));
        if (out) {
            pipeline::OutputOptions oo;
            oo.run_json_head = "{\"input\": " + nlohmann::json(name).dump() + ", \"config\": " +
                               pipeline::configToJson(res.r->options.slam) + "}";
            onFile(*out, [&] { return pipeline::writeOutputs(*out, *res.r, oo); });
        }
    }
    return res;
}

// A scan at a time: register_frame() matches it and returns its pose (KISS-ICP's shape).
class Odometry {
  public:
    Odometry(const std::optional<std::string>& mode, const py::object& config, const std::string& sensor)
        : pipeline_(std::make_unique<pipeline::Pipeline>(options(mode, config, sensor))) {}

    py::array_t<double> registerFrame(const py::handle& points, const std::optional<double>& timestamp,
                                      const py::handle& timestamps) {
        if (!pipeline_) throw py::value_error("register_frame: finish() was called");
        PointCloud scan = cloudFromArray(points, "points", timestamps);
        const double t = timestamp ? *timestamp : last_t_ + 0.1;
        if (!steps_.empty() && !(t > last_t_))
            throw py::value_error("timestamp: " + std::to_string(t) + " does not follow the previous scan's " +
                                  std::to_string(last_t_));
        const odometry::OdometryStep* s = nullptr;
        {
            py::gil_scoped_release unlocked;
            s = &pipeline_->add(t, scan);
        }
        steps_.push_back(s->T_world_sensor);
        last_reliable_ = s->verdict.reliable;
        last_verdict_ = s->verdict.reliable ? "reliable" : s->verdict.reasonText();
        last_t_ = t;
        return arrayFromPose(s->T_world_sensor);
    }
    RunResult finish() {
        if (!pipeline_) throw py::value_error("finish: called twice");
        RunResult res;
        {
            py::gil_scoped_release unlocked;
            res.r = std::make_shared<pipeline::Result>(pipeline_->finish());
        }
        pipeline_.reset();
        return res;
    }
    py::array_t<double> poses() const { return arrayFromPoses(steps_); }
    py::array_t<double> localMap() const {
        if (!pipeline_) throw py::value_error("local_map: finish() was called");
        return arrayFromCloud(pipeline_->localMap());
    }
    bool lastReliable() const { return last_reliable_; }
    const std::string& lastVerdict() const { return last_verdict_; }

  private:
    std::unique_ptr<pipeline::Pipeline> pipeline_;
    std::vector<Eigen::Isometry3d> steps_;
    double last_t_ = -0.1;
    bool last_reliable_ = true;
    std::string last_verdict_ = "reliable";
};

}  // namespace

void bindPipeline(py::module_& m) {
    bindRunResult(m);
    py::class_<Odometry>(m, "Odometry", R"(LiDAR odometry a scan at a time, with the pose graph behind it.

mode: "default" or "paper" (default: the config's, else default); config: a Config, a dict or
YAML text with run --config's nested keys (docs/config.md); sensor: auto | none | kitti | hdl64e |
hdl32e | vlp16 | os1-64.)")
        .def(py::init<const std::optional<std::string>&, const py::object&, const std::string&>(),
             py::arg("mode") = py::none(), py::arg("config") = py::none(), py::arg("sensor") = "auto")
        .def("register_frame", &Odometry::registerFrame, py::arg("points"), py::arg("timestamp") = py::none(),
             py::arg("timestamps") = py::none(),
             "Matches the next scan (N x 3 or N x 4); returns its 4 x 4 pose in the first scan's frame. "
             "timestamp: the scan's time in s (default: 0.1 s after the previous scan); timestamps: each "
             "point's time in s from the scan's (negative before it), which deskews the scan "
             "(odometry.deskew_times).")
        .def_property_readonly("poses", &Odometry::poses, "N x 4 x 4: every scan's odometry pose so far")
        .def_property_readonly("local_map", &Odometry::localMap,
                               "N x 3: what the next scan is matched against (default mode's local map, world frame)")
        .def_property_readonly("last_reliable", &Odometry::lastReliable, "the last match's verdict")
        .def_property_readonly("last_verdict", &Odometry::lastVerdict, "\"reliable\" or why not")
        .def("finish", &Odometry::finish, "Optimises the pose graph once more; returns the RunResult.");
    m.def("run", &runSequence, py::arg("input"), py::arg("mode") = py::none(), py::arg("config") = py::none(),
          py::arg("sensor") = "auto", py::arg("out") = py::none(),
          R"(The whole sequence through odometry, the pose graph and loop closure, as `ndtslam run`.

input: a folder (KITTI layout or *.pcd / *.ply / *.bin), a ROS1 bag, or the scans themselves: an
iterable of N x 3 / N x 4 arrays (0.1 s apart) or of (t, points[, pose[, point_times]]) tuples,
as simulate() yields; mode, config and sensor as for Odometry; out: also write run's files into this folder. The Python lock is released.)");
}

}  // namespace ndtslam::python
