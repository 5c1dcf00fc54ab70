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

}  // namespace

PointCloud roadPoints(const PointCloud& scan, const RoadConfig& c) {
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
    PointCloud road;
    for (std::size_t i = 0; i < scan.size(); i += stride) {
        const Eigen::Vector3f& q = scan.points[i];
        if (!inRing(q)) continue;
        if (double(q.z()) <= lowest[columnKey(q.x(), q.y(), c.cell)] + c.band) road.pushFrom(scan, i);
    }
    return road;
}

namespace {

// Least-squares plane z = a x + b y + c, refitted once without the points more than 10 cm off
// (walls' feet and kerbs are the lowest of their columns too).
std::optional<Eigen::Vector3d> fitGround(const PointCloud& road, int min_points) {
    std::vector<Eigen::Vector3d> pts;
    for (const Eigen::Vector3f& q : road.points) pts.push_back(q.cast<double>());
    std::vector<const Eigen::Vector3d*> use;
    for (const Eigen::Vector3d& q : pts) use.push_back(&q);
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

// Road points in the world per 1 m column: mean height, and mean horizontal range from the
// sensor that saw them.
struct RoadCell {
    double x = 0, y = 0, z = 0, range = 0;
    int n = 0;
};
std::unordered_map<std::uint64_t, RoadCell> roadCells(const PointCloud& road, const Eigen::Isometry3d& T) {
    std::unordered_map<std::uint64_t, RoadCell> cells;
    for (const Eigen::Vector3f& qf : road.points) {
        const Eigen::Vector3d q = qf.cast<double>(), w = T * q;
        RoadCell& m = cells[columnKey(w.x(), w.y(), 1.0)];
        m.x += w.x(), m.y += w.y(), m.z += w.z(), m.range += std::hypot(q.x(), q.y());
        ++m.n;
    }
    for (auto& entry : cells) {
        RoadCell& m = entry.second;
        m.x /= m.n, m.y /= m.n, m.z /= m.n, m.range /= m.n;
    }
    return cells;
}

// One observation per 1 m cell both scans saw: dz = z_a - z_b against the regressors of
// p0 + p1 x + p2 y - tan(e) (r_a - r_b) + the road's rise between the two means, x and y
// relative to scan a's sensor.
using ConeVector = Eigen::Matrix<double, 9, 1>;
struct ConeObservation {
    ConeVector f;  // regressors: plane (3), cone (1), the road's gradient (5)
    double dz;
};
std::vector<ConeObservation> coneObservations(const PointCloud& a, const Eigen::Isometry3d& T_a, const PointCloud& b,
                                              const Eigen::Isometry3d& T_b) {
    const auto ca = roadCells(a, T_a), cb = roadCells(b, T_b);
    const Eigen::Vector3d o = T_a.translation();
    std::vector<ConeObservation> obs;
    for (const auto& [key, m] : ca) {
        const auto it = cb.find(key);
        if (it == cb.end() || m.n < 2 || it->second.n < 2) continue;
        const RoadCell& q = it->second;
        const double x = 0.5 * (m.x + q.x) - o.x(), y = 0.5 * (m.y + q.y) - o.y();
        // The two means lie at different places in the cell (dx, dy apart), so their heights
        // also differ by the road's gradient times that: the gradient of a quadratic road
        // surface, (g1 + 2 g3 x + g4 y, g2 + g4 x + 2 g5 y), fitted with the rest.
        const double dx = m.x - q.x, dy = m.y - q.y;
        ConeObservation ob;
        ob.f << 1.0, x, y, -(m.range - q.range), dx, dy, 2.0 * x * dx, y * dx + x * dy, 2.0 * y * dy;
        ob.dz = m.z - q.z;
        obs.push_back(ob);
    }
    return obs;
}

// Iteratively reweighted least squares, Tukey weights of `scale`: cells where the two scans
// saw different things (a car, a kerb's edge) drop out. Empty when ill-posed.
std::optional<ConeVector> fitRobust(const std::vector<ConeObservation>& obs, double scale) {
    ConeVector x = ConeVector::Zero();
    for (int pass = 0; pass < 6; ++pass) {
        Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Zero();
        ConeVector g = ConeVector::Zero();
        for (const ConeObservation& ob : obs) {
            double w = 1.0;
            if (pass > 0) {
                const double u = (ob.dz - ob.f.dot(x)) / scale;
                if (std::abs(u) >= 1.0) continue;
                w = (1.0 - u * u) * (1.0 - u * u);
            }
            A += w * ob.f * ob.f.transpose();
            g += w * ob.dz * ob.f;
        }
        const Eigen::LDLT<Eigen::Matrix<double, 9, 9>> ldlt(A);
        const ConeVector pivots = ldlt.vectorD().cwiseAbs();
        if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > 1e-14 * pivots.maxCoeff())) return std::nullopt;
        x = ldlt.solve(g);
        if (!x.allFinite()) return std::nullopt;
    }
    return x;
}

}  // namespace

std::optional<Eigen::Vector3d> roadNormal(const PointCloud& scan, const RoadConfig& c) {
    const auto abc = fitGround(roadPoints(scan, c), c.min_points);
    if (!abc) return std::nullopt;
    return Eigen::Vector3d(-(*abc)[0], -(*abc)[1], 1.0).normalized();
}

std::optional<double> elevationErrorFromPair(const PointCloud& road_a, const Eigen::Isometry3d& T_world_a,
                                             const PointCloud& road_b, const Eigen::Isometry3d& T_world_b,
                                             std::size_t min_cells) {
    const std::vector<ConeObservation> obs = coneObservations(road_a, T_world_a, road_b, T_world_b);
    if (obs.size() < std::max<std::size_t>(min_cells, 4)) return std::nullopt;
    // Without spread in r_a - r_b (a turn on the spot) the cone is the plane's offset.
    double sum = 0.0, sum2 = 0.0;
    for (const ConeObservation& ob : obs) sum += ob.f(3), sum2 += ob.f(3) * ob.f(3);
    const double n = double(obs.size()), var = sum2 / n - (sum / n) * (sum / n);
    if (!(var > 0.25)) return std::nullopt;
    const auto x = fitRobust(obs, 0.03);
    if (!x) return std::nullopt;
    return rad2deg(std::atan((*x)(3)));
}

ElevationError summarizeElevationError(std::vector<double> samples_deg) {
    ElevationError e;
    e.pairs = samples_deg.size();
    if (samples_deg.empty()) return e;
    std::sort(samples_deg.begin(), samples_deg.end());
    auto at = [&](double q) { return samples_deg[std::size_t(q * double(samples_deg.size() - 1) + 0.5)]; };
    e.median_deg = at(0.5);
    e.p25_deg = at(0.25);
    e.p75_deg = at(0.75);
    return e;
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
