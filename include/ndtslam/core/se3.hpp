#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ndtslam {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}

// Rotation matrix of a rotation vector (axis * angle), Rodrigues.
Eigen::Matrix3d expSO3(const Eigen::Vector3d& omega);
// Rotation vector of a rotation matrix (inverse of expSO3, angle in [0, pi]).
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R);

// Pose from x,y,z (m) and roll, pitch, yaw (rad), R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Isometry3d poseFromXYZRPY(double x, double y, double z, double roll, double pitch,
                                 double yaw);

// Roll, pitch, yaw (rad) of R = Rz(yaw) Ry(pitch) Rx(roll); pitch in [-pi/2, pi/2].
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

// T with its rotation projected back onto SO(3) (through a unit quaternion). Poses chained
// over thousands of scans must be kept orthonormal: an inverse taken as the transpose of a
// slightly scaled rotation feeds the scale back into the next prediction.
Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T);

// Whether M is a rigid transform as a user gives one: finite, the rotation orthonormal to
// 1e-4, the last row 0 0 0 1. The message for one that is not is kNotRigid.
inline bool isRigid(const Eigen::Matrix4d& M) {
    return M.allFinite() && M.topLeftCorner<3, 3>().isUnitary(1e-4) &&
           M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1));
}
inline constexpr const char* kNotRigid = "not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)";

// Applies the local update [dt, domega] used by the NDT solver: R <- exp(domega) R, t <- t + dt.
Eigen::Isometry3d applyUpdate(const Eigen::Isometry3d& T, const Vector6d& delta);

// Translation error (m) and rotation error (rad) of `estimate` against `truth`.
double translationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);
double rotationError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace ndtslam
