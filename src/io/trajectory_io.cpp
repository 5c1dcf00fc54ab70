#include "ndtslam/io/trajectory_io.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "ndtslam/core/error.hpp"

namespace ndtslam::io {

namespace {

std::ifstream openText(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path, "no such file");
    if (std::filesystem::is_directory(path, ec)) throw Error(path, "is a directory, expected a file");
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open for reading");
    return f;
}

bool blankOrComment(const std::string& line) {
    const auto p = line.find_first_not_of(" \t\r");
    return p == std::string::npos || line[p] == '#';
}

Eigen::Isometry3d from3x4(const std::vector<double>& v, std::size_t off = 0) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) T.matrix()(r, c) = v[off + std::size_t(4 * r + c)];
    // Re-orthonormalise (files carry 6-9 significant digits).
    T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
    return T;
}

}  // namespace

bool parseNumberLine(const std::string& line, std::vector<double>& out) {
    out.clear();
    std::string s = line;
    for (char& c : s)
        if (c == ',' || c == '\t' || c == ';') c = ' ';
    std::istringstream ss(s);
    std::string tok;
    while (ss >> tok) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0' || !std::isfinite(v)) return false;
        out.push_back(v);
    }
    return true;
}

void checkMonotonic(const std::string& path, const Trajectory& tr) {
    for (std::size_t i = 1; i < tr.size(); ++i)
        if (!(tr[i].t > tr[i - 1].t))
            throw Error(path, "timestamps not strictly increasing at pose " + std::to_string(i + 1) +
                                  " (" + std::to_string(tr[i - 1].t) + " then " +
                                  std::to_string(tr[i].t) + ")");
}

Trajectory readTum(const std::string& path) {
    std::ifstream f = openText(path);
    Trajectory out;
    std::string line;
    std::vector<double> v;
    for (int no = 1; std::getline(f, line); ++no) {
        if (blankOrComment(line)) continue;
        if (!parseNumberLine(line, v) || v.size() != 8)
            throw Error(path + ":" + std::to_string(no),
                        "expected 8 numbers 't x y z qx qy qz qw' (TUM format)");
        const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
        if (!(std::abs(q.norm() - 1.0) < 1e-2))
            throw Error(path + ":" + std::to_string(no), "quaternion is not unit length");
        StampedPose p;
        p.t = v[0];
        p.T.linear() = q.normalized().toRotationMatrix();
        p.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
        out.push_back(p);
    }
    if (out.empty()) throw Error(path, "contains no poses");
    checkMonotonic(path, out);
    return out;
}

std::string tumLine(double t, const Eigen::Isometry3d& T) {
    std::ostringstream ss;
    ss << std::fixed << std::setprecision(9);
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector3d p = T.translation();
    ss << t << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << q.x() << ' ' << q.y() << ' '
       << q.z() << ' ' << q.w() << '\n';
    return ss.str();
}

std::string kittiLine(const Eigen::Isometry3d& T) {
    std::ostringstream ss;
    ss << std::setprecision(9);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) ss << T.matrix()(r, c) << (r == 2 && c == 3 ? '\n' : ' ');
    return ss.str();
}

void writeTum(const std::string& path, const Trajectory& trajectory) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp);
        if (!f) throw Error(path, "cannot write (folder missing or not writable)");
        for (const StampedPose& p : trajectory) f << tumLine(p.t, p.T);
        if (!f) {
            std::filesystem::remove(tmp);
            throw Error(path, "write failed");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        throw Error(path, "cannot move the written file into place");
    }
}

Trajectory readKittiPoses(const std::string& path, const std::string& calib,
                          const std::string& times) {
    Eigen::Isometry3d Tr = Eigen::Isometry3d::Identity();
    if (!calib.empty()) {
        std::ifstream c = openText(calib);
        std::string line;
        bool found = false;
        std::vector<double> v;
        while (std::getline(c, line)) {
            if (line.rfind("Tr:", 0) != 0) continue;
            if (!parseNumberLine(line.substr(3), v) || v.size() != 12)
                throw Error(calib, "the Tr: line needs 12 numbers");
            Tr = from3x4(v);
            found = true;
        }
        if (!found) throw Error(calib, "no 'Tr:' line (velodyne -> cam0 calibration)");
    }
    std::vector<double> stamps;
    if (!times.empty()) {
        std::ifstream t = openText(times);
        std::string line;
        std::vector<double> v;
        for (int no = 1; std::getline(t, line); ++no) {
            if (blankOrComment(line)) continue;
            if (!parseNumberLine(line, v) || v.size() != 1)
                throw Error(times + ":" + std::to_string(no), "expected one time in seconds");
            stamps.push_back(v[0]);
        }
    }
    std::ifstream f = openText(path);
    Trajectory out;
    std::string line;
    std::vector<double> v;
    const Eigen::Isometry3d Tr_inv = Tr.inverse();
    for (int no = 1; std::getline(f, line); ++no) {
        if (blankOrComment(line)) continue;
        if (!parseNumberLine(line, v) || v.size() != 12)
            throw Error(path + ":" + std::to_string(no), "expected 12 numbers (KITTI 3x4 pose)");
        StampedPose p;
        const std::size_t i = out.size();
        if (!stamps.empty() && i >= stamps.size())
            throw Error(times, "has fewer times than " + path + " has poses");
        p.t = stamps.empty() ? 0.1 * double(i) : stamps[i];
        p.T = Tr_inv * from3x4(v) * Tr;
        out.push_back(p);
    }
    if (out.empty()) throw Error(path, "contains no poses");
    checkMonotonic(times.empty() ? path : times, out);
    return out;
}

}  // namespace ndtslam::io
