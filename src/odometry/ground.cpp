// Ground planes of the local map and the point-to-plane refinement of z, roll and pitch.
#include "ndtslam/odometry/ground.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ndtslam/core/se3.hpp"

namespace ndtslam::odometry {

PointCloud withoutGround(const PointCloud& scan, double cell, double band, int keep_every) {
    // The lowest point of each column. (A column under a car roof holds the roof only, which
    // then counts as ground: a few points less to match. A 3x3 neighbourhood would take the
    // road beside it instead, but on a 5 % slope it spans 0.3 m more than a column.)
    const double inv = 1.0 / cell;
    VoxelIndexMap index(scan.size() / 8 + 16);
    std::vector<float> low;
    std::vector<std::int32_t> col(scan.size(), -1);
    for (std::size_t i = 0; i < scan.size(); ++i) {
        const Eigen::Vector3f& p = scan.points[i];
        Eigen::Array3i v;
        if (!voxelCoords(Eigen::Vector3d(p.x(), p.y(), 0.0), inv, v)) continue;
        bool inserted = false;
        const std::int32_t c = index.findOrInsert(packVoxel(v.x(), v.y(), 0), std::int32_t(low.size()), inserted);
        if (inserted) low.push_back(p.z());
        else low[std::size_t(c)] = std::min(low[std::size_t(c)], p.z());
        col[i] = c;
    }
    PointCloud out;
    out.reserve(scan.size(), scan.hasIntensity());
    std::size_t ground = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
        if (col[i] < 0 || scan.points[i].z() > low[std::size_t(col[i])] + float(band) ||
            (keep_every > 0 && ground++ % std::size_t(keep_every) == 0))
            out.pushFrom(scan, i);
    return out;
}

GroundMap::GroundMap(const std::vector<Eigen::Vector3f>& pts, const GroundConfig& cfg)
    : inv_cell_(1.0 / cfg.cell), index_(pts.size() / 8 + 16) {
    // Pass 1: the lowest point of every column.
    std::vector<std::int32_t> col(pts.size(), -1);
    std::vector<double> zmin;
    std::vector<std::int64_t> cx, cy;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        Eigen::Array3i v;
        if (!voxelCoords(Eigen::Vector3d(pts[i].x(), pts[i].y(), 0.0), inv_cell_, v) || !std::isfinite(pts[i].z()))
            continue;
        bool inserted = false;
        const std::int32_t c = index_.findOrInsert(packVoxel(v.x(), v.y(), 0), std::int32_t(zmin.size()), inserted);
        if (inserted) {
            zmin.push_back(pts[i].z());
            cx.push_back(v.x());
            cy.push_back(v.y());
        } else {
            zmin[c] = std::min<double>(zmin[c], pts[i].z());
        }
        col[i] = c;
    }
    // Pass 2: least-squares plane z = a x + b y + c of each column's lowest band, in
    // coordinates relative to the column centre and its lowest point (well conditioned).
    // A column whose band took in a kerb's step or a wall's foot fits worse than max_rms and
    // is left out: there are hundreds of clean road columns around the vehicle.
    struct Sums {
        double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;
    };
    const std::size_t ncol = zmin.size();
    auto local = [&](std::size_t i, std::int32_t c) {
        return Eigen::Vector3d(pts[i].x() - (double(cx[c]) + 0.5) * cfg.cell,
                               pts[i].y() - (double(cy[c]) + 0.5) * cfg.cell, pts[i].z() - zmin[c]);
    };
    std::vector<Sums> s(ncol);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::int32_t c = col[i];
        if (c < 0) continue;
        const Eigen::Vector3d q = local(i, c);
        if (q.z() > cfg.band) continue;
        Sums& m = s[c];
        m.n += 1;
        m.x += q.x();
        m.y += q.y();
        m.z += q.z();
        m.xx += q.x() * q.x();
        m.xy += q.x() * q.y();
        m.yy += q.y() * q.y();
        m.xz += q.x() * q.z();
        m.yz += q.y() * q.z();
        m.zz += q.z() * q.z();
    }
    const double max_slope = std::tan(deg2rad(cfg.max_slope_deg));
    // The points must spread over the column, not lie along a line (a kerb, a bus's lower
    // edge): smallest xy variance at least that of a strip a quarter of the column wide.
    const double min_spread = (cfg.cell * cfg.cell) / 192.0;
    planes_.assign(ncol, {Eigen::Vector3d::Zero(), 0.0});
    for (std::size_t c = 0; c < ncol; ++c) {
        const Sums& q = s[c];
        if (q.n < cfg.min_points) continue;
        const double mx = q.x / q.n, my = q.y / q.n;
        Eigen::Matrix2d cov;
        cov << q.xx / q.n - mx * mx, q.xy / q.n - mx * my, q.xy / q.n - mx * my, q.yy / q.n - my * my;
        if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov, Eigen::EigenvaluesOnly).eigenvalues()(0) < min_spread)
            continue;
        Eigen::Matrix3d A;
        A << q.xx, q.xy, q.x, q.xy, q.yy, q.y, q.x, q.y, q.n;
        const Eigen::Vector3d abc = A.ldlt().solve(Eigen::Vector3d(q.xz, q.yz, q.z));
        const double a = abc(0), b = abc(1), k = abc(2);
        if (!abc.allFinite() || std::hypot(a, b) > max_slope) continue;
        const double sse = q.zz - 2 * (a * q.xz + b * q.yz + k * q.z) + a * a * q.xx + 2 * a * b * q.xy +
                           2 * a * k * q.x + b * b * q.yy + 2 * b * k * q.y + k * k * q.n;
        if (std::sqrt(std::max(0.0, sse) / q.n) > cfg.max_rms) continue;
        // z - a (X - X0) - b (Y - Y0) = k + zmin  ->  n.p = d with n = (-a, -b, 1) / norm.
        const double X0 = (double(cx[c]) + 0.5) * cfg.cell, Y0 = (double(cy[c]) + 0.5) * cfg.cell;
        const double norm = std::sqrt(1.0 + a * a + b * b);
        planes_[c].n = Eigen::Vector3d(-a, -b, 1.0) / norm;
        planes_[c].d = (k + zmin[c] - a * X0 - b * Y0) / norm;
    }
}

bool GroundMap::plane(double x, double y, Eigen::Vector3d& n, double& d) const {
    Eigen::Array3i v;
    if (planes_.empty() || !voxelCoords(Eigen::Vector3d(x, y, 0.0), inv_cell_, v)) return false;
    const std::int32_t c = index_.find(packVoxel(v.x(), v.y(), 0));
    if (c < 0 || planes_[c].n.z() == 0.0) return false;
    n = planes_[c].n;
    d = planes_[c].d;
    return true;
}

GroundFit refineOnGround(const GroundMap& ground, const PointCloud& scan, const Eigen::Isometry3d& T0,
                         const GroundConfig& cfg) {
    GroundFit fit;
    fit.T_world_sensor = T0;
    const GroundFit unchanged = fit;  // any failed iteration leaves the pose as given
    if (ground.columns() == 0) return fit;
    // Candidates: points within twice the gate of a ground plane at the starting pose.
    std::vector<std::size_t> cand;
    Eigen::Vector3d n;
    double d = 0.0;
    const double max_range2 = cfg.max_range > 0.0 ? cfg.max_range * cfg.max_range : 1e300;
    for (std::size_t i = 0; i < scan.size(); ++i) {
        if (scan.points[i].head<2>().cast<double>().squaredNorm() > max_range2) continue;
        const Eigen::Vector3d p = T0 * scan.points[i].cast<double>();
        if (ground.plane(p.x(), p.y(), n, d) && std::abs(n.dot(p) - d) < 2.0 * cfg.gate) cand.push_back(i);
    }
    if (cand.size() < std::size_t(cfg.min_matches)) return unchanged;
    Eigen::Isometry3d T = T0;
    for (int it = 0; it < cfg.iterations; ++it) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        int count = 0;
        double sse = 0.0;
        const Eigen::Matrix3d R = T.linear();
        for (std::size_t i : cand) {
            const Eigen::Vector3d ps = scan.points[i].cast<double>();
            const Eigen::Vector3d p = R * ps + T.translation();
            if (!ground.plane(p.x(), p.y(), n, d)) continue;
            const double r = n.dot(p) - d;
            if (std::abs(r) > cfg.gate) continue;
            // p(dz, wx, wy) = R exp([wx, wy, 0]) ps + t + dz e_z.
            const Eigen::Vector3d Rn = R.transpose() * n;
            const Eigen::Vector3d J(n.z(), Rn.dot(Eigen::Vector3d::UnitX().cross(ps)),
                                    Rn.dot(Eigen::Vector3d::UnitY().cross(ps)));
            const double w = std::abs(r) <= cfg.huber ? 1.0 : cfg.huber / std::abs(r);
            H += w * J * J.transpose();
            g += w * r * J;
            sse += r * r;
            ++count;
        }
        if (count < cfg.min_matches) return unchanged;
        // Roll and pitch need ground on both sides and ahead/behind: reject thin support (a
        // single lane seen through traffic) by the smallest eigenvalue per point.
        const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(H, Eigen::EigenvaluesOnly).eigenvalues();
        if (!(ev(0) > 0.05 * count)) return unchanged;
        const Eigen::Vector3d delta = -H.ldlt().solve(g);
        if (!delta.allFinite()) return unchanged;
        T.linear() = R * expSO3(Eigen::Vector3d(delta(1), delta(2), 0.0));
        T.translation().z() += delta(0);
        fit.matches = count;
        fit.rms = std::sqrt(sse / count);
        fit.applied = true;
        if (std::abs(delta(0)) < 1e-5 && delta.tail<2>().norm() < 1e-6) break;
    }
    fit.T_world_sensor = orthonormalized(T);
    return fit;
}

}  // namespace ndtslam::odometry
