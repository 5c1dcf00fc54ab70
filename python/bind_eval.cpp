// ndtslam.evaluate: a trajectory against ground truth, the numbers of `ndtslam eval`'s
// summary.json.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/eval/metrics.hpp"

namespace ndtslam::python {

namespace {

// (times, poses) as read_trajectory returns them.
io::Trajectory trajectoryFrom(const py::handle& h, const char* what) {
    if (!py::isinstance<py::tuple>(h) || py::len(h) != 2)
        throw py::value_error(std::string(what) + ": expected (times, poses) as read_trajectory returns them");
    const auto pair = py::reinterpret_borrow<py::tuple>(h);
    return trajectoryFromArrays(pair[0], pair[1], what);
}

// summary.json's numbers (eval::metricsJson) and each epoch's errors.
py::dict summary(const eval::EvalResult& r, const std::string& align) {
    py::dict j;
    j["epochs"] = r.epochs.size();
    j["duration_s"] = r.duration_s;
    j["alignment"] = align;
    j.attr("update")(py::module_::import("json").attr("loads")(eval::metricsJson(r)));
    py::array_t<double> errors({py::ssize_t(r.epochs.size()), py::ssize_t(7)});
    auto w = errors.mutable_unchecked<2>();
    for (std::size_t i = 0; i < r.epochs.size(); ++i) {
        const eval::EpochError& e = r.epochs[i];
        const double row[7] = {e.t, e.lateral, e.longitudinal, e.altitude, e.horizontal, e.error_3d, e.rpe_trans};
        for (int k = 0; k < 7; ++k) w(py::ssize_t(i), k) = row[k];
    }
    j["errors"] = errors;  // errors.csv's t, lateral, longitudinal, altitude, horizontal, 3D, RPE
    return j;
}

}  // namespace

void bindEval(py::module_& m) {
    m.def(
        "evaluate",
        [](const py::handle& estimate, const py::handle& ground_truth, const std::string& align, const std::string& at,
           double max_dt) {
            eval::EvalConfig cfg;
            cfg.alignment = eval::alignmentFromString(align);
            if (at == "gt") cfg.at = eval::AssociateAt::GroundTruth;
            else if (at == "estimate") cfg.at = eval::AssociateAt::Estimate;
            else throw py::value_error("at: expected gt or estimate, got '" + at + "'");
            if (!(max_dt > 0.0)) throw py::value_error("max_dt: must be positive seconds");
            cfg.max_dt = max_dt;
            const io::Trajectory est = trajectoryFrom(estimate, "estimate"), gt = trajectoryFrom(ground_truth, "ground_truth");
            eval::EvalResult r;
            {
                py::gil_scoped_release unlocked;
                r = eval::evaluate(est, gt, cfg);
            }
            return summary(r, align);
        },
        py::arg("estimate"), py::arg("ground_truth"), py::arg("align") = "initial", py::arg("at") = "gt",
        py::arg("max_dt") = 0.5,
        R"(Errors of a trajectory against ground truth in ENU, as `ndtslam eval` (summary.json's numbers).

estimate, ground_truth: (times, poses) as read_trajectory returns them (KITTI poses with their
calib.txt, so both are LiDAR poses). align: initial (the paper's) | se3 | none; at: gt | estimate.
Returns a dict: lateral, longitudinal, altitude, horizontal, error_3d, paper_2d, paper_3d (each
mean, std, rmse, max), the gradients, ate_rmse_m, rpe_*, kitti_* and `errors` (N x 7: t,
lateral, longitudinal, altitude, horizontal, 3D, RPE).)");
}

}  // namespace ndtslam::python
