#include "ndtslam/core/se3.hpp"

#include <algorithm>
#include <cmath>

namespace ndtslam {

Eigen::Matrix3d expSO3(const Eigen::Vector3d& omega) {
    const double theta = omega.norm();
    if (theta < 1e-12) return Eigen::Matrix3d::Identity() + skew(omega);
    return Eigen::AngleAxisd(theta, omega / theta).toRotationMatrix();
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
    const Eigen::AngleAxisd aa(R);
    return aa.axis() * aa.angle();
}

Eigen::Isometry3d poseFromXYZRPY(double x, double y, double z, double roll, double pitch,
                                 double yaw) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
}

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
    const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
    const double roll = std::atan2(R(2, 1), R(2, 2));
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    return Eigen::Vector3d(roll, pitch, yaw);
}

Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T) {
    Eigen::Isometry3d out = T;
    out.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
    return out;
}

Eigen::Isometry3d applyUpdate(const Eigen::Isometry3d& T, const Vector6d& delta) {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = expSO3(delta.tail<3>()) * T.linear();
    out.translation() = T.translation() + delta.head<3>();
    // Re-orthonormalised so that long runs of updates stay in SO(3).
    return orthonormalized(out);
}

double translationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
    return (estimate.translation() - truth.translation()).norm();
}

double rotationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
    // Via the quaternion: accurate for small angles, unlike acos of the trace.
    const Eigen::Quaterniond dq(truth.linear().transpose() * estimate.linear());
    return 2.0 * std::atan2(dq.vec().norm(), std::abs(dq.w()));
}

}  // namespace ndtslam
