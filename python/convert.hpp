#pragma once
// numpy arrays to and from the library's types, and the library's errors as Python's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::python {

namespace py = pybind11;

// An Error about a file (missing, unreadable, corrupt): OSError in Python. Every other
// ndtslam::Error is a ValueError; both carry the CLI's message.
struct FileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Calls f; an Error naming `path` becomes a FileError (the file is at fault), others stay.
template <class F>
auto onFile(const std::string& path, F&& f) {
    try {
        return f();
    } catch (const Error& e) {
        if (e.where() == path) throw FileError(e.what());
        throw;
    }
}

// N x 3 or N x 4 (x, y, z[, intensity]) of any real dtype and any strides, and optionally N
// per-point times (s from the scan's time stamp). Rows with a non-finite x, y or z are dropped,
// as the file readers drop them; any other shape, or a time that is not finite, is a
// ValueError naming `what`.
PointCloud cloudFromArray(const py::handle& array, const char* what, const py::handle& times = py::none());
py::array_t<double> arrayFromCloud(const PointCloud& cloud);  // N x 3, float64

// Any array-like as float64 (a copy only where the dtype differs); empty when it is not one.
inline py::array_t<double, py::array::forcecast> asDoubleArray(const py::handle& h) {
    return py::array_t<double, py::array::forcecast>::ensure(h);  // clears the Python error itself
}

// A 4 x 4 rigid transform (None: identity); ValueError naming `what` otherwise.
Eigen::Isometry3d poseFromArray(const py::handle& array, const char* what);
py::array_t<double> arrayFromMatrix(const Eigen::MatrixXd& m);
inline py::array_t<double> arrayFromPose(const Eigen::Isometry3d& T) { return arrayFromMatrix(T.matrix()); }
py::array_t<double> arrayFromPoses(const std::vector<Eigen::Isometry3d>& poses);  // N x 4 x 4

// A trajectory as (times N, poses N x 4 x 4) and back; ValueError naming `what` for other shapes.
py::tuple arraysFromTrajectory(const io::Trajectory& trajectory);
io::Trajectory trajectoryFromArrays(const py::handle& times, const py::handle& poses, const char* what);

}  // namespace ndtslam::python
