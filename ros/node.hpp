#pragma once
// ndtslam as a ROS1 node: PointCloud2 scans in; odometry, TF, the keyframe path, the map and
// diagnostics out. The subscriber only queues (ScanQueue); a worker thread runs the library's
// Pipeline, so a slow scan never blocks the callback, and scans that arrive faster than they
// are matched are dropped, oldest first, and counted.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <thread>

#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/pipeline/pipeline.hpp"
#include "ndtslam_ros/SaveMap.h"
#include "ndtslam_ros/SaveTrajectory.h"
#include "node_params.hpp"
#include "scan_queue.hpp"

namespace ndtslam::ros_node {

class Node {
  public:
    Node(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params);
    ~Node();
    // Processes what is queued, stops the worker and, with ~output_dir, writes the outputs of
    // `ndtslam run` there. Called once, after ros::spin() returns.
    void shutdown();

  private:
    struct Arrival {
        sensor_msgs::PointCloud2ConstPtr msg;
        std::chrono::steady_clock::time_point received;  // in the callback
    };
    void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
    void onFix(const sensor_msgs::NavSatFixConstPtr& msg);
    std::string addGnssPriors();  // the fixes as priors; run.json's "gnss" ("" without)
    void work();
    void process(const Arrival& arrival);
    void publishStep(const odometry::OdometryStep& s, double dt, const ros::Time& stamp);
    void publishPath(const ros::Time& stamp);
    void publishMapIfDue(const ros::Time& stamp);
    void publishDiagnostics(const ros::WallTimerEvent&);
    bool saveMap(ndtslam_ros::SaveMap::Request& req, ndtslam_ros::SaveMap::Response& res);
    bool saveTrajectory(ndtslam_ros::SaveTrajectory::Request& req, ndtslam_ros::SaveTrajectory::Response& res);
    void resolveExtrinsic(const std::string& cloud_frame);
    Eigen::Isometry3d toBase(const Eigen::Isometry3d& T_world_sensor) const;  // odom <- base

    ros::NodeHandle nh_, pnh_;
    NodeParams params_;
    ros::Subscriber cloud_sub_, fix_sub_;
    ros::Publisher odom_pub_, path_pub_, map_pub_, diag_pub_;
    ros::ServiceServer save_map_srv_, save_traj_srv_;
    ros::WallTimer diag_timer_;
    tf2_ros::TransformBroadcaster tf_out_;
    tf2_ros::Buffer tf_buffer_;
    tf2_ros::TransformListener tf_in_;

    mutable std::mutex pipeline_mutex_;  // the Pipeline and what the worker publishes
    pipeline::Pipeline pipeline_;
    ScanQueue<Arrival> queue_;
    std::thread worker_;
    bool extrinsic_known_ = false;
    double last_t_ = -1e300;
    std::size_t last_keyframes_ = 0, last_loops_ = 0;
    ros::WallTime last_map_;

    // For the diagnostics (read on the spinner thread).
    std::atomic<std::size_t> received_{0}, processed_{0}, bad_{0}, degenerate_{0}, unreliable_{0};
    // Latency: from the callback to the odometry published (queue wait included).
    std::atomic<double> radius95_{0.0}, last_latency_ms_{0.0}, latency_sum_ms_{0.0};
    std::atomic<double> busy_s_{0.0};       // the worker's time on scans
    std::atomic<double> first_t_{-1e300};   // stamp of the first matched scan
    std::string last_verdict_ = "no scan yet";  // under pipeline_mutex_
    std::mutex fixes_mutex_;
    std::vector<io::GnssFix> fixes_;  // for the final solve
    bool shut_down_ = false;
};

}  // namespace ndtslam::ros_node
