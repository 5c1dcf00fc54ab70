// ndtslam.register: one NDT match with its verdict, as `ndtslam register` makes it.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/uncertainty/verdict.hpp"

namespace ndtslam::python {

namespace {

// What `ndtslam register` prints, as attributes.
struct RegisterResult {
    uncertainty::Match match;
    std::size_t source_points = 0, target_points = 0;
};

// register()'s settings beyond the clouds and the guess, as `ndtslam register`'s options.
struct RegisterSettings {
    std::optional<std::vector<double>> resolutions;
    double voxel = 0.2;
    uncertainty::MatchConfig match;
};

uncertainty::MatchConfig matchConfig(const RegisterSettings& s, const std::string& neighbors) {
    uncertainty::MatchConfig c = s.match;
    if (s.resolutions) c.resolutions = *s.resolutions;
    if (!neighbors.empty()) c.ndt.neighbors = ndt::neighborSearchFromString(neighbors);
    uncertainty::validateMatchConfig(c, s.voxel, [](const std::string& setting) { return setting; });
    return c;
}

void bindRegisterResult(py::module_& m) {
    using R = RegisterResult;
    py::class_<R>(m, "RegisterResult", "The result of register(): the pose, its verdict and the optimiser's numbers.")
        .def_property_readonly("transform", [](const R& r) { return arrayFromPose(r.match.result.T_target_source); },
                               "4 x 4: maps source points into the target frame")
        .def_property_readonly("converged", [](const R& r) { return r.match.result.converged; },
                               "the optimiser met its stopping rule (a wrong local minimum does too)")
        .def_property_readonly("reliable", [](const R& r) { return r.match.verdict.reliable; },
                               "the verdict: overlap, inliers, conditioning and a second start agree")
        .def_property_readonly("verdict",
                               [](const R& r) { return r.match.verdict.reliable ? std::string("reliable")
                                                                                : r.match.verdict.reasonText(); })
        .def_property_readonly("inlier_fraction", [](const R& r) { return r.match.result.inlier_fraction; })
        .def_property_readonly("median_residual_m", [](const R& r) { return r.match.result.median_residual_m; })
        .def_property_readonly("conditioning", [](const R& r) { return r.match.verdict.conditioning; })
        .def_property_readonly("second_start_m", [](const R& r) { return r.match.verdict.second_start_m; })
        .def_property_readonly("second_start_deg", [](const R& r) { return r.match.verdict.second_start_deg; })
        .def_property_readonly("iterations", [](const R& r) { return r.match.result.iterations; })
        .def_property_readonly("score", [](const R& r) { return r.match.result.score; })
        .def_property_readonly("nvtl", [](const R& r) { return r.match.result.nvtl; })
        .def_property_readonly("matched_fraction", [](const R& r) { return r.match.result.matched_fraction; })
        .def_property_readonly("hessian", [](const R& r) { return arrayFromMatrix(r.match.result.hessian); },
                               "6 x 6 of the cost at the optimum, order tx, ty, tz, rx, ry, rz (rotation vector, rad)")
        .def_property_readonly("time_s", [](const R& r) { return r.match.result.time_s; }, "the match alone")
        .def_property_readonly("target_time_s", [](const R& r) { return r.match.result.target_time_s; },
                               "building the target's cells")
        .def_property_readonly("verify_time_s", [](const R& r) { return r.match.verify_time_s; })
        .def_property_readonly("source_points", [](const R& r) { return r.source_points; })
        .def_property_readonly("target_points", [](const R& r) { return r.target_points; })
        .def("__repr__", [](const R& r) {
            const Eigen::Vector3d t = r.match.result.T_target_source.translation();
            return "RegisterResult(translation=[" + std::to_string(t.x()) + ", " + std::to_string(t.y()) + ", " +
                   std::to_string(t.z()) + "], reliable=" + (r.match.verdict.reliable ? "True" : "False") + ")";
        });
}

}  // namespace

void bindMatch(py::module_& m) {
    bindRegisterResult(m);
    const ndt::NdtConfig ndt_defaults;
    m.def(
        "register",
        [](const py::handle& source, const py::handle& target, const py::handle& guess,
           const std::optional<std::vector<double>>& resolutions, double voxel, int coarse_stride, bool verify,
           int threads, const std::string& neighbors, double epsilon, double step, int max_iterations, int min_points,
           double eigen_ratio, double outlier_ratio) {
            RegisterSettings settings{resolutions, voxel, {}};
            uncertainty::MatchConfig& c = settings.match;
            c.coarse_stride = coarse_stride;
            c.verify = verify;
            c.ndt.num_threads = threads;
            c.ndt.transformation_epsilon = epsilon;
            c.ndt.step_size = step;
            c.ndt.max_iterations = max_iterations;
            c.ndt.min_points_per_cell = min_points;
            c.ndt.min_eigen_ratio = eigen_ratio;
            c.ndt.outlier_ratio = outlier_ratio;
            const uncertainty::MatchConfig config = matchConfig(settings, neighbors);
            const Eigen::Isometry3d T0 = poseFromArray(guess, "guess");
            PointCloud s = cloudFromArray(source, "source"), t = cloudFromArray(target, "target");
            RegisterResult r;
            {
                py::gil_scoped_release unlocked;
                s = voxelDownsample(s, voxel);
                t = voxelDownsample(t, voxel);
                r.match = uncertainty::matchClouds(s, t, T0, config);
            }
            r.source_points = s.size();
            r.target_points = t.size();
            return r;
        },
        py::arg("source"), py::arg("target"), py::arg("guess") = py::none(), py::arg("resolutions") = py::none(),
        py::arg("voxel") = 0.2, py::arg("coarse_stride") = uncertainty::MatchConfig{}.coarse_stride,
        py::arg("verify") = true, py::arg("threads") = 1, py::arg("neighbors") = "",
        py::arg("epsilon") = ndt_defaults.transformation_epsilon, py::arg("step") = ndt_defaults.step_size,
        py::arg("max_iterations") = ndt_defaults.max_iterations, py::arg("min_points") = ndt_defaults.min_points_per_cell,
        py::arg("eigen_ratio") = ndt_defaults.min_eigen_ratio, py::arg("outlier_ratio") = ndt_defaults.outlier_ratio,
        R"(Aligns source to target with NDT (eq 1-3), as `ndtslam register` does.

source, target: N x 3 or N x 4 arrays (x, y, z[, intensity]); rows with NaN are dropped.
guess: 4 x 4 initial pose of the source in the target frame (default identity).
resolutions: NDT cell sizes in m, coarse to fine (default 8, 4, 2, 1).
voxel: both clouds are downsampled to voxel centroids of this edge first (0: not).
coarse_stride: levels coarser than the finest use every n-th source point.
verify: a second start 1 m / 5 deg away checks the result (the verdict's last test).
threads: worker threads (the result is the same for any count).
neighbors: direct1 | direct7 | direct27 | radius (default direct1).
epsilon: transformation epsilon (m); step: line-search step bound (m); max_iterations: per
resolution; min_points: points needed for a cell; eigen_ratio: covariance eigenvalue floor
relative to the largest; outlier_ratio: uniform outlier share.
Each is `ndtslam register`'s option of that name (resolutions: --resolution).
The Python lock is released while matching.)");
}

}  // namespace ndtslam::python
