#include "ndtslam/eval/realism.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "ndtslam/core/statistics.hpp"
#include "ndtslam/core/voxel_hash.hpp"

namespace ndtslam::eval {

namespace {

struct Moments {
    std::size_t n = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum2 = Eigen::Matrix3d::Zero();
    void add(const Eigen::Vector3d& p) {
        ++n;
        sum += p;
        sum2 += p * p.transpose();
    }
};

void classifyCells(const PointCloud& scan, const ShapeConfig& c, ScanShape& s) {
    std::unordered_map<VoxelKey, Moments> cells;
    const double inv = 1.0 / c.cell;
    for (const Eigen::Vector3f& q : scan.points) {
        Eigen::Array3i v;
        if (q.allFinite() && voxelCoords(q.cast<double>(), inv, v))
            cells[packVoxel(v.x(), v.y(), v.z())].add(q.cast<double>());
    }
    std::size_t linear = 0, planar = 0, scattered = 0;
    for (const auto& [key, m] : cells) {
        if (m.n < std::size_t(c.min_cell_points)) continue;
        const Eigen::Vector3d mean = m.sum / double(m.n);
        const Eigen::Matrix3d cov = m.sum2 / double(m.n) - mean * mean.transpose();
        const Eigen::Vector3d e =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly)
                .eigenvalues()
                .cwiseMax(0.0);  // ascending
        if (e[1] < c.ratio * e[2])
            ++linear;
        else if (e[0] < c.ratio * e[1])
            ++planar;
        else
            ++scattered;
    }
    s.cells = linear + planar + scattered;
    if (s.cells == 0) return;
    s.linear = double(linear) / double(s.cells);
    s.planar = double(planar) / double(s.cells);
    s.scattered = double(scattered) / double(s.cells);
}

// Points within ground_band above the lowest point of their ground_cell column.
double groundShare(const PointCloud& scan, const ShapeConfig& c) {
    std::unordered_map<VoxelKey, float> lowest;
    const double inv = 1.0 / c.ground_cell;
    auto column = [&](const Eigen::Vector3f& q) {
        return packVoxel(std::int64_t(std::floor(q.x() * inv)),
                         std::int64_t(std::floor(q.y() * inv)), 0);
    };
    std::size_t n = 0;
    for (const Eigen::Vector3f& q : scan.points) {
        if (!q.allFinite()) continue;
        ++n;
        const auto [it, inserted] = lowest.emplace(column(q), q.z());
        if (!inserted) it->second = std::min(it->second, q.z());
    }
    std::size_t ground = 0;
    for (const Eigen::Vector3f& q : scan.points)
        if (q.allFinite() && q.z() <= lowest[column(q)] + c.ground_band) ++ground;
    return n ? double(ground) / double(n) : 0.0;
}

}  // namespace

ScanShape scanShape(const PointCloud& scan, const ShapeConfig& c) {
    ScanShape s;
    s.range_share.assign(c.range_edges.size() + 1, 0.0);
    for (const Eigen::Vector3f& q : scan.points) {
        if (!q.allFinite()) continue;
        ++s.points;
        const double r = q.cast<double>().norm();
        const std::size_t bin =
            std::size_t(std::upper_bound(c.range_edges.begin(), c.range_edges.end(), r) -
                        c.range_edges.begin());
        s.range_share[bin] += 1.0;
    }
    if (s.points == 0) return s;
    for (double& v : s.range_share) v /= double(s.points);
    s.ground_share = groundShare(scan, c);
    classifyCells(scan, c, s);
    return s;
}

Spread spread(std::vector<double> v) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (v.empty()) return {nan, nan, nan, nan};
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (double x : v) sum += x;
    return {quantileOfSorted(v, 0.5), quantileOfSorted(v, 0.1), quantileOfSorted(v, 0.9), sum / double(v.size())};
}

std::string formatStatistic(double v) {
    if (std::isnan(v)) return "n/a";
    std::ostringstream s;
    if (std::abs(v) >= 1000.0)
        s << std::fixed << std::setprecision(0) << v;
    else
        s << std::setprecision(3) << v;
    return s.str();
}

}  // namespace ndtslam::eval
