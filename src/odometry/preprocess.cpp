// Scan preprocessing for odometry: deskewing, the elevation correction, cropping and the voxel
// grid.
#include <cmath>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/odometry/odometry.hpp"

namespace ndtslam::odometry {

PointCloud deskew(const PointCloud& scan, const Eigen::Isometry3d& motion, int azimuth_sign,
                  const std::vector<float>& times) {
    const Eigen::Vector3d w = logSO3(motion.linear());
    const Eigen::Vector3d v = motion.translation();
    const Eigen::Matrix3d W = skew(w), W2 = W * W;
    PointCloud out = scan;
    for (std::size_t i = 0; i < out.size(); ++i) {
        const Eigen::Vector3d p = out.points[i].cast<double>();
        double s = 0.5;
        if (!times.empty()) s = times[i];
        else s = 0.5 * (azimuth_sign * std::atan2(p.y(), p.x()) / kPi + 1.0);
        const double a = s - 0.5;
        // exp(a [w]x) to second order: the rotation within half a sweep is a few degrees at
        // most, so the third-order term (|a w|^3 / 6) is below 1e-5 rad.
        const Eigen::Vector3d Wp = W * p;
        out.points[i] = (p + a * Wp + 0.5 * a * a * (W2 * p) + a * v).cast<float>();
    }
    return out;
}

PointCloud deskewByTimes(const PointCloud& scan, const Eigen::Isometry3d& motion, double dt) {
    std::vector<float> fraction(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i) fraction[i] = float(0.5 + scan.time[i] / dt);
    return deskew(scan, motion, 0, fraction);
}

void raiseElevations(PointCloud& cloud, double degrees) {
    if (degrees == 0.0) return;
    // Each point's elevation angle up by a, its range and azimuth kept:
    // z' = z cos a + r_h sin a, r_h' = r_h cos a - z sin a.
    const double a = deg2rad(degrees), ca = std::cos(a), sa = std::sin(a);
    for (auto& q : cloud.points) {
        const double x = q.x(), y = q.y(), z = q.z(), rh = std::sqrt(x * x + y * y);
        if (rh < 1e-9) continue;
        const double rh2 = rh * ca - z * sa, z2 = z * ca + rh * sa;
        const double k = rh2 / rh;
        q = Eigen::Vector3f(float(x * k), float(y * k), float(z2));
    }
}

PointCloud preprocess(const PointCloud& scan, const OdometryConfig& c) {
    PointCloud p = scan;
    dropNonFinite(p);
    cropRange(p, c.min_range, c.max_range);
    raiseElevations(p, c.vertical_correction_deg);
    if (c.remove_ego) {
        PointCloud kept;
        kept.reserve(p.size(), p.hasIntensity(), p.hasTime());
        const Eigen::Vector3f h = c.ego_box_half.cast<float>();
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Eigen::Vector3f& q = p.points[i];
            if (std::abs(q.x()) <= h.x() && std::abs(q.y()) <= h.y() && std::abs(q.z()) <= h.z())
                continue;
            kept.pushFrom(p, i);
        }
        p = std::move(kept);
    }
    return voxelDownsample(p, c.voxel);
}

}  // namespace ndtslam::odometry
