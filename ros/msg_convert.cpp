#include "msg_convert.hpp"

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_eigen/tf2_eigen.h>

#include <cmath>

namespace ndtslam::ros_node {

namespace {

// sqrt of the 0.95 quantile of chi-square with 2 degrees of freedom.
constexpr double kSigmasIn95Radius = 2.4477468306808166;

Eigen::Matrix3d orientationCovariance(const odometry::OdometryStep& s, const Eigen::Matrix3d& R_base_sensor) {
    const Eigen::Matrix3d info = s.uncertainty.information.bottomRightCorner<3, 3>();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    if (info.allFinite() && info.determinant() > 0.0) cov = info.inverse();
    return R_base_sensor * cov * R_base_sensor.transpose();
}

}  // namespace

nav_msgs::Odometry odometryMsg(const odometry::OdometryStep& s, const OdometryMsgInput& in,
                               const std::string& frame, const std::string& child_frame) {
    nav_msgs::Odometry m;
    m.header.stamp = in.stamp;
    m.header.frame_id = frame;
    m.child_frame_id = child_frame;
    m.pose.pose = tf2::toMsg(in.T_odom_base);
    const double sigma = in.radius95_m / kSigmasIn95Radius;
    for (int a = 0; a < 3; ++a) m.pose.covariance[std::size_t(7 * a)] = sigma * sigma;
    const Eigen::Matrix3d rot = orientationCovariance(s, in.T_base_sensor.linear());
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m.pose.covariance[std::size_t(6 * (3 + a) + 3 + b)] = rot(a, b);
    if (in.dt > 0.0) {
        // The step in the base frame over its duration (child frame, as nav_msgs/Odometry says).
        const Eigen::Isometry3d step = in.T_base_sensor * s.T_prev_curr * in.T_base_sensor.inverse();
        const Eigen::AngleAxisd turn(step.linear());
        const Eigen::Vector3d v = step.translation() / in.dt, w = turn.axis() * turn.angle() / in.dt;
        m.twist.twist.linear.x = v.x(), m.twist.twist.linear.y = v.y(), m.twist.twist.linear.z = v.z();
        m.twist.twist.angular.x = w.x(), m.twist.twist.angular.y = w.y(), m.twist.twist.angular.z = w.z();
    }
    return m;
}

geometry_msgs::TransformStamped transformMsg(const Eigen::Isometry3d& T, const ros::Time& stamp,
                                             const std::string& frame, const std::string& child_frame) {
    geometry_msgs::TransformStamped m = tf2::eigenToTransform(T);
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.child_frame_id = child_frame;
    return m;
}

geometry_msgs::PoseStamped poseMsg(const Eigen::Isometry3d& T, const ros::Time& stamp, const std::string& frame) {
    geometry_msgs::PoseStamped m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.pose = tf2::toMsg(T);
    return m;
}

sensor_msgs::PointCloud2 cloudMsg(const PointCloud& cloud, const Eigen::Isometry3d& T, std::size_t max_points,
                                  const ros::Time& stamp, const std::string& frame) {
    const std::size_t stride = cloud.size() > max_points ? (cloud.size() + max_points - 1) / max_points : 1;
    sensor_msgs::PointCloud2 m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    sensor_msgs::PointCloud2Modifier mod(m);
    mod.setPointCloud2FieldsByString(1, "xyz");
    mod.resize((cloud.size() + stride - 1) / stride);
    sensor_msgs::PointCloud2Iterator<float> x(m, "x"), y(m, "y"), z(m, "z");
    for (std::size_t i = 0; i < cloud.size(); i += stride, ++x, ++y, ++z) {
        const Eigen::Vector3d p = T * cloud.points[i].cast<double>();
        *x = float(p.x()), *y = float(p.y()), *z = float(p.z());
    }
    return m;
}

}  // namespace ndtslam::ros_node
