// ndtslam.evaluate: a trajectory against ground truth, the numbers of `ndtslam eval`'s
// summary.json.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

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

// One column of a reliability mapping as doubles, n long; empty when the column is absent and
// not required.
std::vector<double> boundColumn(const py::dict& columns, const char* name, bool required, std::size_t n) {
    if (!columns.contains(name)) {
        if (required) throw py::value_error(std::string("reliability: no column '") + name + "'");
        return {};
    }
    const auto a = asDoubleArray(columns[name]);
    if (!a || a.ndim() != 1 || (n && std::size_t(a.size()) != n))
        throw py::value_error(std::string("reliability: column '") + name + "' must be 1-D, one value a time");
    const auto values = a.unchecked<1>();  // strided: a column of a structured array is a view
    std::vector<double> v(std::size_t(a.size()));
    for (py::ssize_t i = 0; i < a.size(); ++i) v[std::size_t(i)] = values(i);
    if (!std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }))
        throw py::value_error(std::string("reliability: column '") + name + "' has a value that is not finite");
    return v;
}

// The bounds of RunResult.reliability (t, reliability_m, radius95_m) against the error.
eval::BoundStats bounds(const eval::EvalResult& r, const py::handle& reliability, double max_dt) {
    if (reliability.is_none()) return {};
    if (!py::isinstance<py::dict>(reliability))
        throw py::value_error("reliability: expected a dict of columns as RunResult.reliability gives them");
    const auto columns = py::reinterpret_borrow<py::dict>(reliability);
    const std::vector<double> t = boundColumn(columns, "t", true, 0);
    if (!std::is_sorted(t.begin(), t.end())) throw py::value_error("reliability: times 't' are not sorted");
    const std::vector<double> paper = boundColumn(columns, "reliability_m", true, t.size());
    const std::vector<double> radius95 = boundColumn(columns, "radius95_m", false, t.size());
    return eval::boundStats(r.epochs, t, paper, radius95, max_dt);
}

// summary.json's numbers (eval::metricsJson, eval::reliabilityJson) and each epoch's errors.
py::dict summary(const eval::EvalResult& r, const std::string& align, const eval::BoundStats& b) {
    py::dict j;
    j["epochs"] = r.epochs.size();
    j["duration_s"] = r.duration_s;
    j["alignment"] = align;
    const py::object loads = py::module_::import("json").attr("loads");
    j.attr("update")(loads(eval::metricsJson(r)));
    j.attr("update")(loads(eval::reliabilityJson(b)));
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
           double max_dt, const py::handle& reliability) {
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
            return summary(r, align, bounds(r, reliability, max_dt));
        },
        py::arg("estimate"), py::arg("ground_truth"), py::arg("align") = "initial", py::arg("at") = "gt",
        py::arg("max_dt") = 0.5, py::arg("reliability") = py::none(),
        R"(Errors of a trajectory against ground truth in ENU, as `ndtslam eval` (summary.json's numbers).

estimate, ground_truth: (times, poses) as read_trajectory returns them (KITTI poses with their
calib.txt, so both are LiDAR poses). align: initial (the paper's) | se3 | none; at: gt | estimate.
reliability: RunResult.reliability (or a dict with t, reliability_m and optionally radius95_m):
the bounds against the true 3D error, as `eval --reliability`.
Returns a dict: lateral, longitudinal, altitude, horizontal, error_3d, paper_2d, paper_3d (each
mean, std, rmse, max), the gradients, ate_rmse_m, rpe_*, kitti_*, reliability, coverage,
radius95, coverage_95 (null without `reliability`) and `errors` (N x 7: t, lateral,
longitudinal, altitude, horizontal, 3D, RPE).)");
}

}  // namespace ndtslam::python
