#pragma once
// numpy arrays to and from the library's types, and the library's errors as Python's.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/point_cloud.hpp"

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

// N x 3 or N x 4 (x, y, z[, intensity]) of any real dtype and any strides. Rows with a
// non-finite x, y or z are dropped, as the file readers drop them; any other shape is a
// ValueError naming `what`.
PointCloud cloudFromArray(const py::handle& array, const char* what);
py::array_t<double> arrayFromCloud(const PointCloud& cloud);  // N x 3, float64

// A 4 x 4 rigid transform (None: identity); ValueError naming `what` otherwise.
Eigen::Isometry3d poseFromArray(const py::handle& array, const char* what);
py::array_t<double> arrayFromMatrix(const Eigen::MatrixXd& m);
inline py::array_t<double> arrayFromPose(const Eigen::Isometry3d& T) { return arrayFromMatrix(T.matrix()); }

}  // namespace ndtslam::python
