// The node's ROS side: subscription, publications, services; the matching is the library's.
#include "node.hpp"

#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <tf2_eigen/tf2_eigen.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "msg_convert.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/navsatfix.hpp"
#include "ndtslam/io/pointcloud2.hpp"

namespace ndtslam::ros_node {

Node::Node(ros::NodeHandle nh, ros::NodeHandle pnh, NodeParams params)
    : nh_(nh),
      pnh_(pnh),
      params_(std::move(params)),
      tf_in_(tf_buffer_),
      pipeline_(params_.options, {[](const std::string& w) { ROS_WARN_STREAM("ndtslam: " << w); }, {}}),
      queue_(std::size_t(params_.queue_size)) {
    extrinsic_known_ = params_.extrinsic_given;
    odom_pub_ = pnh_.advertise<nav_msgs::Odometry>("odometry", 10);
    path_pub_ = pnh_.advertise<nav_msgs::Path>("path", 1, true);
    map_pub_ = pnh_.advertise<sensor_msgs::PointCloud2>("map", 1, true);
    diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
    save_map_srv_ = pnh_.advertiseService("save_map", &Node::saveMap, this);
    save_traj_srv_ = pnh_.advertiseService("save_trajectory", &Node::saveTrajectory, this);
    last_map_ = ros::WallTime::now();
    diag_timer_ = nh_.createWallTimer(ros::WallDuration(1.0), &Node::publishDiagnostics, this);
    worker_ = std::thread([this] { work(); });
    // The queue of the subscriber itself stays small: the ScanQueue is where scans wait.
    cloud_sub_ = nh_.subscribe(params_.points_topic, 2, &Node::onCloud, this, ros::TransportHints().tcpNoDelay());
    if (!params_.gnss_topic.empty()) fix_sub_ = nh_.subscribe(params_.gnss_topic, 100, &Node::onFix, this);
}

void Node::onFix(const sensor_msgs::NavSatFixConstPtr& msg) {
    if (const auto fix = io::gnssFixOf(*msg, msg->header.stamp.toSec())) {
        std::lock_guard<std::mutex> lock(fixes_mutex_);
        fixes_.push_back(*fix);
    }
}

Node::~Node() { shutdown(); }

void Node::onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    ++received_;
    queue_.push({msg, std::chrono::steady_clock::now()});  // never blocks; drops the oldest when full
}

void Node::work() {
    while (auto arrival = queue_.pop()) {
        try {
            process(*arrival);
        } catch (const Error& e) {
            ++bad_;
            ROS_WARN_STREAM("ndtslam: " << e.what() << " (scan skipped)");
        } catch (const std::exception& e) {
            ++bad_;
            ROS_ERROR_STREAM("ndtslam: scan at " << arrival->msg->header.stamp << ": " << e.what() << " (scan skipped)");
        }
    }
}

void Node::process(const Arrival& arrival) {
    const sensor_msgs::PointCloud2& msg = *arrival.msg;
    const auto begin = std::chrono::steady_clock::now();
    const double t = msg.header.stamp.toSec();
    const std::string where = params_.points_topic + " at t=" + std::to_string(t);
    if (!(t > last_t_))
        throw Error(where, "is not after the previous scan (t=" + std::to_string(last_t_) + ")");
    const PointCloud scan = io::decodePointCloud2(io::viewOf(msg), t, where);
    if (scan.size() == 0) throw Error(where, "has no finite points");
    if (!extrinsic_known_) resolveExtrinsic(msg.header.frame_id);
    std::lock_guard<std::mutex> lock(pipeline_mutex_);
    const odometry::OdometryStep& s = pipeline_.add(t, scan);
    const double dt = processed_ > 0 ? t - last_t_ : 0.0;
    last_t_ = t;
    ++processed_;
    degenerate_ += s.degenerate;
    unreliable_ += !s.verdict.reliable;
    last_verdict_ = s.verdict.reliable ? "reliable" : s.verdict.reasonText();
    radius95_ = pipeline_.radius95() > 0.0 ? pipeline_.radius95() : s.uncertainty.reliability_m;
    publishStep(s, dt, msg.header.stamp);
    last_latency_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - arrival.received).count();
    latency_sum_ms_ = latency_sum_ms_ + last_latency_ms_;
    publishPath(msg.header.stamp);
    publishMapIfDue(msg.header.stamp);
    busy_s_ = busy_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    if (first_t_ < -1e299) first_t_ = t;
}

// The extrinsic from TF (base_frame -> the sensor's frame), once, at the first scan; identity
// with a warning when TF has none within ~tf_timeout_s.
void Node::resolveExtrinsic(const std::string& cloud_frame) {
    extrinsic_known_ = true;
    const std::string sensor = params_.sensor_frame.empty() ? cloud_frame : params_.sensor_frame;
    if (sensor.empty() || sensor == params_.base_frame) return;
    try {
        const auto tf = tf_buffer_.lookupTransform(params_.base_frame, sensor, ros::Time(0),
                                                   ros::Duration(params_.tf_timeout_s));
        params_.T_base_sensor = tf2::transformToEigen(tf.transform);
    } catch (const tf2::TransformException&) {
        ROS_WARN_STREAM("ndtslam: no TF " << params_.base_frame << " -> " << sensor << " within "
                                          << params_.tf_timeout_s
                                          << " s: the sensor is taken to be at the base (set ~base_to_sensor)");
    }
}

Eigen::Isometry3d Node::toBase(const Eigen::Isometry3d& T_world_sensor) const {
    // The odometry frame is the first scan's base frame: odom <- base = E world <- sensor E^-1.
    return params_.T_base_sensor * T_world_sensor * params_.T_base_sensor.inverse();
}

void Node::publishStep(const odometry::OdometryStep& s, double dt, const ros::Time& stamp) {
    const Eigen::Isometry3d T_odom_base = toBase(s.T_world_sensor);
    OdometryMsgInput in{T_odom_base, params_.T_base_sensor, radius95_, dt, stamp};
    odom_pub_.publish(odometryMsg(s, in, params_.odom_frame, params_.base_frame));
    if (!params_.publish_tf) return;
    const Eigen::Isometry3d T_map_odom = toBase(pipeline_.mapFromOdometry());
    tf_out_.sendTransform(transformMsg(T_map_odom, stamp, params_.map_frame, params_.odom_frame));
    tf_out_.sendTransform(transformMsg(T_odom_base, stamp, params_.odom_frame, params_.base_frame));
}

void Node::publishPath(const ros::Time& stamp) {
    const std::vector<pipeline::Pipeline::TimedPose> kfs = pipeline_.keyframes();
    const std::size_t loops = pipeline_.loopsVerified();
    if (kfs.size() == last_keyframes_ && loops == last_loops_) return;
    last_keyframes_ = kfs.size();
    last_loops_ = loops;
    nav_msgs::Path path;
    path.header.stamp = stamp;
    path.header.frame_id = params_.map_frame;
    for (const auto& k : kfs) path.poses.push_back(poseMsg(toBase(k.pose), ros::Time(k.t), params_.map_frame));
    path_pub_.publish(path);
}

void Node::publishMapIfDue(const ros::Time& stamp) {
    if ((ros::WallTime::now() - last_map_).toSec() < params_.map_period_s || map_pub_.getNumSubscribers() == 0) return;
    last_map_ = ros::WallTime::now();
    const PointCloud map = pipeline_.map(params_.map_voxel);
    map_pub_.publish(cloudMsg(map, params_.T_base_sensor, std::size_t(params_.map_max_points), stamp,
                              params_.map_frame));
}

}  // namespace ndtslam::ros_node
