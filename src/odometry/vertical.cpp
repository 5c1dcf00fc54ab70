// Road normals of scans and the consistency of a trajectory's height with them.
#include "ndtslam/odometry/vertical.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "ndtslam/core/se3.hpp"

namespace ndtslam::odometry {

namespace {

std::uint64_t columnKey(double x, double y, double cell) {
    const auto i = std::uint64_t(std::int64_t(std::floor(x / cell)));
    const auto j = std::uint64_t(std::int64_t(std::floor(y / cell)));
    return (i << 32) ^ (j & 0xffffffffu);
}

// The scan's road points: the lowest of each column within the ring, and those close above.
std::vector<Eigen::Vector3d> roadPoints(const PointCloud& scan, const RoadConfig& c) {
    std::unordered_map<std::uint64_t, double> lowest;
    const std::size_t stride = std::max<std::size_t>(1, scan.size() / std::max<std::size_t>(1, c.max_points));
    auto inRing = [&](const Eigen::Vector3f& q) {
        const double r = std::hypot(double(q.x()), double(q.y()));
        return r >= c.min_range && r <= c.max_range && q.allFinite();
    };
    for (std::size_t i = 0; i < scan.size(); i += stride) {
        const Eigen::Vector3f& q = scan.points[i];
        if (!inRing(q)) continue;
        auto [it, fresh] = lowest.emplace(columnKey(q.x(), q.y(), c.cell), double(q.z()));
        if (!fresh) it->second = std::min(it->second, double(q.z()));
    }
    std::vector<Eigen::Vector3d> road;
    for (std::size_t i = 0; i < scan.size(); i += stride) {
        const Eigen::Vector3f& q = scan.points[i];
        if (!inRing(q)) continue;
        if (double(q.z()) <= lowest[columnKey(q.x(), q.y(), c.cell)] + c.band)
            road.push_back(q.cast<double>());
    }
    return road;
}

// Least-squares plane z = a x + b y + c, refitted once without the points more than 10 cm off
// (walls' feet and kerbs are the lowest of their columns too).
std::optional<Eigen::Vector3d> fitGround(const std::vector<Eigen::Vector3d>& road, int min_points) {
    std::vector<const Eigen::Vector3d*> use;
    for (const Eigen::Vector3d& q : road) use.push_back(&q);
    Eigen::Vector3d x;
    for (int pass = 0; pass < 2; ++pass) {
        if (use.size() < std::size_t(min_points)) return std::nullopt;
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (const Eigen::Vector3d* q : use) {
            const Eigen::Vector3d r(q->x(), q->y(), 1.0);
            A += r * r.transpose();
            b += r * q->z();
        }
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
        if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return std::nullopt;
        x = ldlt.solve(b);
        if (!x.allFinite()) return std::nullopt;
        std::vector<const Eigen::Vector3d*> kept;
        for (const Eigen::Vector3d* q : use)
            if (std::abs(q->z() - (x.x() * q->x() + x.y() * q->y() + x.z())) < 0.10) kept.push_back(q);
        use.swap(kept);
    }
    return x;
}

}  // namespace

std::optional<Eigen::Vector3d> roadNormal(const PointCloud& scan, const RoadConfig& c) {
    const auto abc = fitGround(roadPoints(scan, c), c.min_points);
    if (!abc) return std::nullopt;
    return Eigen::Vector3d(-(*abc)[0], -(*abc)[1], 1.0).normalized();
}

Eigen::Matrix3d levelRotation(const Eigen::Vector3d& normal) {
    return Eigen::Quaterniond::FromTwoVectors(normal.normalized(), Eigen::Vector3d::UnitZ())
        .toRotationMatrix();
}

VerticalConsistency verticalConsistency(const std::vector<Eigen::Isometry3d>& T,
                                        const std::vector<std::optional<Eigen::Vector3d>>& n,
                                        double min_step_m) {
    VerticalConsistency v;
    double angle_sum = 0.0;
    for (std::size_t i = 1; i < T.size() && i < n.size(); ++i) {
        if (!n[i - 1] || !n[i]) continue;
        const Eigen::Vector3d step = T[i].translation() - T[i - 1].translation();
        const double len = step.norm();
        if (len < min_step_m) continue;
        // The road under the step: the mean of its two ends' normals, in the world.
        const Eigen::Vector3d road =
            (T[i - 1].linear() * *n[i - 1] + T[i].linear() * *n[i]).normalized();
        const double along = road.dot(step);
        const double angle = rad2deg(std::asin(std::clamp(along / len, -1.0, 1.0)));
        ++v.scans;
        v.distance_m += len;
        v.off_road_m += along;
        angle_sum += angle;
        v.max_abs_angle_deg = std::max(v.max_abs_angle_deg, std::abs(angle));
    }
    if (v.scans) v.mean_angle_deg = angle_sum / double(v.scans);
    return v;
}

}  // namespace ndtslam::odometry
