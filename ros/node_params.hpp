#pragma once
// The node's parameters: its own (topics, frames, queue, map) and the run configuration, which
// comes from the YAML file ~config and from parameters of the same keys as `run --config`
// (a parameter wins over the file).
#include <ros/node_handle.h>

#include <Eigen/Geometry>
#include <string>

#include "ndtslam/pipeline/pipeline.hpp"

namespace ndtslam::ros_node {

struct NodeParams {
    std::string points_topic = "/velodyne_points";
    std::string gnss_topic;  // NavSatFix priors for the final solve ("": none)
    std::string map_frame = "map", odom_frame = "odom", base_frame = "base_link";
    std::string sensor_frame;  // "": the clouds' frame_id
    // Pose of the sensor in the base frame; from TF base_frame -> sensor_frame unless given
    // as ~base_to_sensor "x,y,z,roll,pitch,yaw" (m, deg).
    bool extrinsic_given = false;
    Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
    double tf_timeout_s = 0.5;  // how long the first scan waits for that transform
    int queue_size = 4;
    double map_voxel = 0.4, map_period_s = 5.0;
    int map_max_points = 500000;
    bool publish_tf = true;
    std::string output_dir;  // outputs of `ndtslam run` written here at shutdown ("": none)
    pipeline::Options options;
};

// Reads every parameter of the private namespace; throws Error naming the key for an unknown
// key or a bad value (the CLI's messages for the run configuration).
NodeParams readNodeParams(const ros::NodeHandle& private_nh);

}  // namespace ndtslam::ros_node
