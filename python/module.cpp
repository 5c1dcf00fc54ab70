// The ndtslam Python module: numpy in and out over the C++ library (docs/python.md).
#include <pybind11/stl.h>

#include <cmath>

#include "bindings.hpp"
#include "convert.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::python {

PointCloud cloudFromArray(const py::handle& h, const char* what, const py::handle& times_h) {
    const auto a = asDoubleArray(h);
    if (!a || a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4))
        throw py::value_error(std::string(what) + ": expected an N x 3 or N x 4 array of points (x, y, z[, intensity])");
    const bool timed = !times_h.is_none();
    const auto times = timed ? asDoubleArray(times_h) : py::array_t<double, py::array::forcecast>();
    if (timed && (!times || times.ndim() != 1 || times.shape(0) != a.shape(0)))
        throw py::value_error(std::string(what) + ": expected one time per point (" + std::to_string(a.shape(0)) + ")");
    const auto v = a.unchecked<2>();
    const bool with_intensity = a.shape(1) == 4;
    PointCloud c;
    c.reserve(std::size_t(a.shape(0)), with_intensity, timed);
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
        if (!std::isfinite(v(i, 0)) || !std::isfinite(v(i, 1)) || !std::isfinite(v(i, 2))) continue;
        c.points.emplace_back(float(v(i, 0)), float(v(i, 1)), float(v(i, 2)));
        if (with_intensity) c.intensity.push_back(float(v(i, 3)));
        if (!timed) continue;
        const double t = times.at(i);
        if (!std::isfinite(t)) throw py::value_error(std::string(what) + ": point " + std::to_string(i) + "'s time is not finite");
        c.time.push_back(float(t));
    }
    return c;
}

py::array_t<double> arrayFromCloud(const PointCloud& c) {
    py::array_t<double> a({py::ssize_t(c.size()), py::ssize_t(3)});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < c.size(); ++i)
        for (int k = 0; k < 3; ++k) m(py::ssize_t(i), k) = double(c.points[i](k));
    return a;
}

Eigen::Isometry3d poseFromArray(const py::handle& h, const char* what) {
    if (h.is_none()) return Eigen::Isometry3d::Identity();
    const auto a = asDoubleArray(h);
    if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
        throw py::value_error(std::string(what) + ": expected a 4 x 4 transform");
    const auto v = a.unchecked<2>();
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) M(r, c) = v(r, c);
    if (!isRigid(M)) throw py::value_error(std::string(what) + ": " + kNotRigid);
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
}

py::array_t<double> arrayFromMatrix(const Eigen::MatrixXd& m) {
    py::array_t<double> a({py::ssize_t(m.rows()), py::ssize_t(m.cols())});
    auto w = a.mutable_unchecked<2>();
    for (Eigen::Index r = 0; r < m.rows(); ++r)
        for (Eigen::Index c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
    return a;
}

py::array_t<double> arrayFromPoses(const std::vector<Eigen::Isometry3d>& poses) {
    py::array_t<double> a({py::ssize_t(poses.size()), py::ssize_t(4), py::ssize_t(4)});
    auto w = a.mutable_unchecked<3>();
    for (std::size_t i = 0; i < poses.size(); ++i)
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) w(py::ssize_t(i), r, c) = poses[i].matrix()(r, c);
    return a;
}

py::tuple arraysFromTrajectory(const io::Trajectory& t) {
    py::array_t<double> times(py::ssize_t(t.size()));
    auto tw = times.mutable_unchecked<1>();
    std::vector<Eigen::Isometry3d> poses;
    for (std::size_t i = 0; i < t.size(); ++i) {
        tw(py::ssize_t(i)) = t[i].t;
        poses.push_back(t[i].T);
    }
    return py::make_tuple(times, arrayFromPoses(poses));
}

io::Trajectory trajectoryFromArrays(const py::handle& times_h, const py::handle& poses_h, const char* what) {
    const auto times = asDoubleArray(times_h), poses = asDoubleArray(poses_h);
    if (!times || !poses || times.ndim() != 1 || poses.ndim() != 3 || poses.shape(0) != times.shape(0) ||
        poses.shape(1) != 4 || poses.shape(2) != 4)
        throw py::value_error(std::string(what) + ": expected N times and N x 4 x 4 poses");
    io::Trajectory t(std::size_t(times.shape(0)));
    const auto tv = times.unchecked<1>();
    const auto pv = poses.unchecked<3>();
    for (std::size_t i = 0; i < t.size(); ++i) {
        t[i].t = tv(py::ssize_t(i));
        Eigen::Matrix4d M;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) M(r, c) = pv(py::ssize_t(i), r, c);
        if (!isRigid(M)) throw py::value_error(std::string(what) + ": pose " + std::to_string(i) + ": " + kNotRigid);
        t[i].T.matrix() = M;
    }
    return t;
}

namespace {

void bindFiles(py::module_& m) {
    m.def(
        "read_scan",
        [](const std::string& path) {
            return onFile(path, [&] { return arrayFromCloud(io::readPointCloud(path)); });
        },
        py::arg("path"),
        "The points of a scan file (.pcd, .ply, KITTI .bin) as an N x 3 float64 array; non-finite points dropped.");
    m.def(
        "read_trajectory",
        [](const std::string& path, const std::string& format, const std::string& calib, const std::string& times_path) {
            return arraysFromTrajectory(onFile(path, [&] {
                if (format == "tum") return io::readTum(path);
                if (format == "kitti") return io::readKittiPoses(path, calib, times_path);
                throw py::value_error("format: expected tum or kitti, got '" + format + "'");
            }));
        },
        py::arg("path"), py::arg("format") = "tum", py::arg("calib") = "", py::arg("times") = "",
        "(times, poses): an N array of seconds and N x 4 x 4 poses from a TUM or KITTI file; for KITTI, calib "
        "(calib.txt: poses into the LiDAR frame) and times (times.txt; default 0.1 s apart).");
    m.def(
        "write_trajectory",
        [](const std::string& path, const py::handle& times, const py::handle& poses) {
            const io::Trajectory t = trajectoryFromArrays(times, poses, "write_trajectory");
            onFile(path, [&] { io::writeTum(path, t); return 0; });
        },
        py::arg("path"), py::arg("times"), py::arg("poses"), "Writes a TUM trajectory (through a temporary file).");
}

}  // namespace

}  // namespace ndtslam::python

PYBIND11_MODULE(ndtslam, m) {
    using namespace ndtslam::python;
    m.doc() = "NDT-based LiDAR odometry and graph SLAM (Wen, Hsu, Zhang, Sensors 2018) over numpy arrays.";
    py::register_exception<FileError>(m, "FileError", PyExc_OSError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ndtslam::Error& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        }
    });
    bindFiles(m);
    bindConfig(m);
    bindMatch(m);
    bindPipeline(m);
    bindEval(m);
    bindUrban(m);
    bindSim(m);
}
