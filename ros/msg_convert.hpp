#pragma once
// The library's poses, steps and clouds as ROS messages.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/PointCloud2.h>

#include <Eigen/Geometry>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/odometry/odometry.hpp"

namespace ndtslam::ros_node {

struct OdometryMsgInput {
    Eigen::Isometry3d T_odom_base;
    Eigen::Isometry3d T_base_sensor;
    double radius95_m = 0.0;  // the scan's 95 % horizontal radius (the uncertainty model's)
    double dt = 0.0;          // since the previous scan (0: the first)
    ros::Time stamp;
};

// Pose and twist of the base. The pose covariance: position from the 95 % radius (a 2D normal
// whose 95 % circle it is: sigma = radius / sqrt(chi2_2(0.95)) on x, y and z), orientation from
// the match's information (eq 8-10) rotated into the base frame.
nav_msgs::Odometry odometryMsg(const odometry::OdometryStep& s, const OdometryMsgInput& in,
                               const std::string& frame, const std::string& child_frame);
geometry_msgs::TransformStamped transformMsg(const Eigen::Isometry3d& T, const ros::Time& stamp,
                                             const std::string& frame, const std::string& child_frame);
geometry_msgs::PoseStamped poseMsg(const Eigen::Isometry3d& T, const ros::Time& stamp, const std::string& frame);
// x, y, z float32; at most max_points (every k-th point beyond that), moved by T.
sensor_msgs::PointCloud2 cloudMsg(const PointCloud& cloud, const Eigen::Isometry3d& T, std::size_t max_points,
                                  const ros::Time& stamp, const std::string& frame);

}  // namespace ndtslam::ros_node
