// Traffic density from LiDAR (issue: the paper counted vehicles around the ego by hand).
#include "ndtslam/urban/traffic.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/voxel_hash.hpp"

namespace ndtslam::urban {

std::vector<Vehicle> detectVehicles(const PointCloud& scan, const TrafficConfig& c) {
    // 1. Ground: lowest z per horizontal cell (with its 8 neighbours, to bridge car roofs that
    //    fill a whole cell).
    const double inv_g = 1.0 / c.ground_cell;
    VoxelIndexMap gidx(scan.size() / 8 + 16);
    std::vector<double> gmin;
    std::vector<Eigen::Array3i> gcoords;
    auto gkey = [&](const Eigen::Vector3d& p, Eigen::Array3i& v) {
        v = Eigen::Array3i(int(std::floor(p.x() * inv_g)), int(std::floor(p.y() * inv_g)), 0);
        return packVoxel(v.x(), v.y(), 0);
    };
    for (const auto& pf : scan.points) {
        const Eigen::Vector3d p = pf.cast<double>();
        if (p.head<2>().norm() > c.radius + 2 * c.ground_cell) continue;
        Eigen::Array3i v;
        bool ins = false;
        const std::int32_t i = gidx.findOrInsert(gkey(p, v), std::int32_t(gmin.size()), ins);
        if (ins) gmin.push_back(p.z()), gcoords.push_back(v);
        else gmin[std::size_t(i)] = std::min(gmin[std::size_t(i)], p.z());
    }
    // The lowest point of a cell and its 8 neighbours: once per cell with points, and for a
    // cell without points (under a car) when asked.
    auto lowestAround = [&](const Eigen::Array3i& v) {
        double g = 1e300;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy) {
                const std::int32_t n = gidx.find(packVoxel(v.x() + dx, v.y() + dy, 0));
                if (n >= 0) g = std::min(g, gmin[std::size_t(n)]);
            }
        return g;
    };
    std::vector<double> gnear(gmin.size());
    for (std::size_t k = 0; k < gmin.size(); ++k) gnear[k] = lowestAround(gcoords[k]);
    auto ground = [&](const Eigen::Vector3d& p) {
        Eigen::Array3i v;
        const std::int32_t i = gidx.find(gkey(p, v));
        return i >= 0 ? gnear[std::size_t(i)] : lowestAround(v);
    };
    // 2. Above-ground points within the radius, voxelised; 3. connected voxels form clusters.
    //    (Flat arrays: each kept point's voxel, the voxels' points gathered by a counting sort.)
    const double inv_c = 1.0 / c.cluster_voxel;
    VoxelIndexMap vidx(scan.size() / 4 + 16);
    std::vector<Eigen::Array3i> vox;
    std::vector<std::int32_t> pvox;          // per kept point: its voxel
    std::vector<Eigen::Vector3d> kept;
    for (const auto& pf : scan.points) {
        const Eigen::Vector3d p = pf.cast<double>();
        if (p.head<2>().squaredNorm() > c.radius * c.radius) continue;
        const double hg = p.z() - ground(p);
        if (hg < c.min_height_above_ground || hg > c.max_height_above_ground) continue;
        Eigen::Array3i v;
        if (!voxelCoords(p, inv_c, v)) continue;
        bool ins = false;
        const std::int32_t i = vidx.findOrInsert(packVoxel(v.x(), v.y(), v.z()), std::int32_t(vox.size()), ins);
        if (ins) vox.push_back(v);
        pvox.push_back(i);
        kept.push_back(p);
    }
    std::vector<std::int32_t> start(vox.size() + 1, 0), order(kept.size());
    for (std::int32_t v : pvox) ++start[std::size_t(v) + 1];
    for (std::size_t k = 0; k < vox.size(); ++k) start[k + 1] += start[k];
    {
        std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < kept.size(); ++i) order[std::size_t(fill[std::size_t(pvox[i])]++)] = std::int32_t(i);
    }
    // The occupied voxels in a dense grid over their extent (one cell of margin), for the
    // 26-neighbourhood: 27 array reads a voxel instead of 27 hash lookups.
    Eigen::Array3i lo(0, 0, 0), hi(0, 0, 0);
    if (!vox.empty()) lo = hi = vox[0];
    for (const auto& v : vox) lo = lo.min(v), hi = hi.max(v);
    lo -= 1, hi += 1;
    const Eigen::Array<std::int64_t, 3, 1> dim = (hi - lo + 1).cast<std::int64_t>();
    const bool dense = dim.prod() <= std::int64_t(1) << 24;  // 64 MB at most; else the hash
    std::vector<std::int32_t> grid;
    auto at = [&](const Eigen::Array3i& v) {
        return (std::int64_t(v.z() - lo.z()) * dim.y() + (v.y() - lo.y())) * dim.x() + (v.x() - lo.x());
    };
    if (dense) {
        grid.assign(std::size_t(dim.prod()), -1);
        for (std::size_t k = 0; k < vox.size(); ++k) grid[std::size_t(at(vox[k]))] = std::int32_t(k);
    }
    auto occupied = [&](const Eigen::Array3i& v) {
        return dense ? grid[std::size_t(at(v))] : vidx.find(packVoxel(v.x(), v.y(), v.z()));
    };
    std::vector<int> label(vox.size(), -1);
    std::vector<Vehicle> out;
    std::vector<std::size_t> stack, members;
    std::vector<Eigen::Vector3d> pts;
    for (std::size_t s = 0; s < vox.size(); ++s) {
        if (label[s] >= 0) continue;
        stack.assign(1, s);
        members.clear();
        label[s] = int(s);
        while (!stack.empty()) {
            const std::size_t k = stack.back();
            stack.pop_back();
            members.push_back(k);
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const std::int32_t n = occupied(vox[k] + Eigen::Array3i(dx, dy, dz));
                        if (n >= 0 && label[std::size_t(n)] < 0) label[std::size_t(n)] = int(s), stack.push_back(std::size_t(n));
                    }
        }
        std::size_t count = 0;
        for (std::size_t k : members) count += std::size_t(start[k + 1] - start[k]);
        if (int(count) < c.min_points) continue;
        pts.clear();
        for (std::size_t k : members)
            for (std::int32_t j = start[k]; j < start[k + 1]; ++j) pts.push_back(kept[std::size_t(order[std::size_t(j)])]);
        // 4. Oriented box in the ground plane (PCA of x, y), height from the ground.
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (const auto& p : pts) mean += p.head<2>();
        mean /= double(pts.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const auto& p : pts) cov += (p.head<2>() - mean) * (p.head<2>() - mean).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        const Eigen::Vector2d axis = es.eigenvectors().col(1), side(-axis.y(), axis.x());
        double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300, z1 = -1e300, gz = 1e300;
        for (const auto& p : pts) {
            const Eigen::Vector2d d = p.head<2>() - mean;
            a0 = std::min(a0, d.dot(axis)), a1 = std::max(a1, d.dot(axis));
            b0 = std::min(b0, d.dot(side)), b1 = std::max(b1, d.dot(side));
            z1 = std::max(z1, p.z());
        }
        gz = ground(Eigen::Vector3d(mean.x(), mean.y(), 0.0));
        // 5. A vehicle's body reaches down along its length; tree crowns and lamp posts stand
        // on a thin trunk: the points below 1.3 m must span half the length at least. (This
        // also drops vehicles seen only above another one: dense traffic is under-counted.)
        double l0 = 1e300, l1 = -1e300;
        for (const auto& p : pts)
            if (p.z() - gz < 1.3) {
                const double a = (p.head<2>() - mean).dot(axis);
                l0 = std::min(l0, a), l1 = std::max(l1, a);
            }
        if (!(l1 - l0 >= 0.5 * (a1 - a0))) continue;
        Vehicle v;
        v.length = a1 - a0;
        v.width = b1 - b0;
        v.height = z1 - gz;
        v.points = pts.size();
        const Eigen::Vector2d ctr = mean + axis * 0.5 * (a0 + a1) + side * 0.5 * (b0 + b1);
        v.centre = Eigen::Vector3d(ctr.x(), ctr.y(), gz + 0.5 * v.height);
        v.yaw = std::atan2(axis.y(), axis.x());
        if (v.length < c.min_length || v.length > c.max_length || v.width > c.max_width || v.height < c.min_height ||
            v.height > c.max_height)
            continue;
        if (v.width < c.min_width) {
            v.face = c.face_corridor > 0.0 && std::abs(v.centre.y()) <= c.face_corridor &&
                     std::abs(v.centre.x()) <= c.face_reach;
            if (!v.face) continue;
        }
        out.push_back(v);
    }
    return out;
}

void markMoving(std::vector<Vehicle>& cur, const std::vector<Vehicle>& prev,
                const Eigen::Isometry3d& T_prev_curr, double dt, const TrafficConfig& c) {
    if (!(dt > 0.0)) return;
    for (Vehicle& v : cur) {
        const Eigen::Vector3d p = T_prev_curr * v.centre;  // into the previous scan's frame
        double best = 3.0;
        for (const Vehicle& q : prev) best = std::min(best, (q.centre - p).head<2>().norm());
        v.moving = best < 3.0 && best / dt > c.moving_speed;
    }
}

MovingObjectFilter::Detection MovingObjectFilter::detect(const PointCloud& scan) const {
    Detection d;
    d.vehicles = detectVehicles(scan, config_);
    d.label.assign(scan.size(), -1);
    if (d.vehicles.empty()) return d;
    std::vector<Eigen::Vector2d> axis(d.vehicles.size());  // (cos, sin) of each vehicle's yaw
    for (std::size_t k = 0; k < d.vehicles.size(); ++k) axis[k] = {std::cos(d.vehicles[k].yaw), std::sin(d.vehicles[k].yaw)};
    for (std::size_t i = 0; i < scan.size(); ++i) {
        const Eigen::Vector3d p = scan.points[i].cast<double>();
        for (std::size_t k = 0; k < d.vehicles.size(); ++k) {
            const Vehicle& m = d.vehicles[k];
            const Eigen::Vector3d e = p - m.centre;
            const double reach = 0.5 * (m.length + m.width) + 2.0 * margin_;  // >= the corner's distance
            if (e.head<2>().squaredNorm() > reach * reach) continue;
            const double a = axis[k].x() * e.x() + axis[k].y() * e.y();
            const double b = -axis[k].y() * e.x() + axis[k].x() * e.y();
            if (std::abs(a) <= m.length / 2 + margin_ && std::abs(b) <= m.width / 2 + margin_ &&
                std::abs(e.z()) <= m.height / 2 + margin_) {
                d.label[i] = std::int32_t(k);
                break;
            }
        }
    }
    return d;
}

namespace {
PointCloud withoutVehicles(const PointCloud& scan, const std::vector<std::int32_t>& label,
                           const std::vector<char>& drop, std::size_t& removed) {
    removed = 0;
    PointCloud out;
    out.reserve(scan.size(), scan.hasIntensity());
    for (std::size_t i = 0; i < scan.size(); ++i) {
        if (label[i] >= 0 && drop[std::size_t(label[i])]) {
            ++removed;
            continue;
        }
        out.pushFrom(scan, i);
    }
    return out;
}
}  // namespace

PointCloud MovingObjectFilter::apply(const PointCloud& scan, const Detection& d, const Eigen::Isometry3d& T_prev_curr,
                                     double dt, std::size_t& removed, PointCloud* moving_only) {
    if (d.label.size() != scan.size()) throw Error("moving-object filter", "detection is of another scan");
    if (moving_only) *moving_only = PointCloud{};
    std::vector<Vehicle> v = d.vehicles;  // marked here, kept for the next call
    if (has_previous_) markMoving(v, previous_, T_prev_curr, dt, config_);
    // While the ego barely moves by the prediction (a start, a stop, or a match that stalled),
    // vehicles driving along with it look parked, and they hold the match at zero motion:
    // every vehicle goes then.
    const bool slow = all_when_slow_ && T_prev_curr.translation().norm() < config_.moving_speed * dt;
    std::vector<char> drop(v.size(), 0), moving(v.size(), 0);
    bool any = false, any_parked = false;
    last_moving_ = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
        moving[k] = char(v[k].moving);
        any = (drop[k] = char(v[k].moving || slow)) || any;
        any_parked = any_parked || !v[k].moving;
        last_moving_ += v[k].moving ? 1 : 0;
    }
    previous_ = std::move(v);
    has_previous_ = true;
    removed = 0;
    if (!any) return scan;
    if (slow && any_parked && moving_only) {
        std::size_t unused = 0;
        *moving_only = withoutVehicles(scan, d.label, moving, unused);
    }
    return withoutVehicles(scan, d.label, drop, removed);
}

TrafficConfig movingFilterConfig(double voxel) {
    TrafficConfig c;
    c.radius = 40.0;
    if (voxel > 0.0) {
        c.cluster_voxel = std::max(c.cluster_voxel, 1.5 * voxel);
        c.min_points = 8;
    }
    return c;
}

std::string trafficClass(double n, const TrafficConfig& c) {
    if (n < 2.0) return "light";
    if (n <= double(c.normal_max)) return "normal";
    if (n < double(c.dense_min)) return "intermediate";
    return "dense";
}

}  // namespace ndtslam::urban
