// The node's diagnostics, services and shutdown.
#include <diagnostic_msgs/DiagnosticArray.h>

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "node.hpp"

namespace ndtslam::ros_node {

namespace {

diagnostic_msgs::KeyValue keyValue(const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    return kv;
}

template <class T>
std::string text(T v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

void Node::publishDiagnostics(const ros::WallTimerEvent&) {
    diagnostic_msgs::DiagnosticStatus st;
    st.name = ros::this_node::getName() + ": odometry";
    st.hardware_id = params_.points_topic;
    std::string verdict;
    double last_t = 0.0;
    {
        std::lock_guard<std::mutex> lock(pipeline_mutex_);
        verdict = last_verdict_;
        last_t = processed_ ? last_t_ : first_t_.load();
    }
    const double busy = busy_s_;
    const std::size_t dropped = queue_.dropped();
    st.level = verdict == "reliable" && dropped == 0 ? diagnostic_msgs::DiagnosticStatus::OK
                                                     : diagnostic_msgs::DiagnosticStatus::WARN;
    st.message = dropped ? "falling behind: " + text(dropped) + " scans dropped" : "match: " + verdict;
    st.values = {keyValue("scans_received", text(received_.load())),
                 keyValue("scans_processed", text(processed_.load())),
                 keyValue("scans_dropped", text(dropped)),
                 keyValue("scans_rejected", text(bad_.load())),
                 keyValue("queue", text(queue_.size()) + "/" + text(queue_.capacity())),
                 keyValue("scans_per_s", text(busy > 0.0 ? double(processed_) / busy : 0.0)),
                 keyValue("real_time_factor", text(busy > 0.0 ? (last_t - first_t_) / busy : 0.0)),
                 keyValue("latency_ms", text(last_latency_ms_.load())),
                 keyValue("latency_ms_mean", text(processed_ ? latency_sum_ms_ / double(processed_) : 0.0)),
                 keyValue("match_verdict", verdict),
                 keyValue("unreliable_matches", text(unreliable_.load())),
                 keyValue("degenerate_scans", text(degenerate_.load())),
                 keyValue("radius95_m", text(radius95_.load()))};
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = ros::Time::now();
    a.status.push_back(st);
    diag_pub_.publish(a);
}

bool Node::saveMap(ndtslam_ros::SaveMap::Request& req, ndtslam_ros::SaveMap::Response& res) {
    try {
        const double voxel = req.resolution > 0.0f ? double(req.resolution) : params_.map_voxel;
        PointCloud map;
        {
            std::lock_guard<std::mutex> lock(pipeline_mutex_);
            map = pipeline_.map(voxel);
        }
        if (map.empty()) throw Error(req.destination, "no map yet (no keyframe)");
        for (auto& p : map.points) p = (params_.T_base_sensor.cast<float>() * p).eval();
        io::writePcd(req.destination, map);
        res.success = true;
        res.message = req.destination + ": " + text(map.size()) + " points";
    } catch (const Error& e) {
        res.success = false;
        res.message = e.what();
    }
    return true;
}

bool Node::saveTrajectory(ndtslam_ros::SaveTrajectory::Request& req, ndtslam_ros::SaveTrajectory::Response& res) {
    try {
        const std::string format = req.format.empty() ? "tum" : req.format;
        if (format != "tum" && format != "kitti") throw Error("format", "expected tum or kitti, got '" + format + "'");
        std::vector<pipeline::Pipeline::TimedPose> poses;
        {
            std::lock_guard<std::mutex> lock(pipeline_mutex_);
            poses = pipeline_.trajectory();
        }
        if (poses.empty()) throw Error(req.destination, "no trajectory yet (no scan)");
        std::ostringstream out;
        for (const auto& p : poses) {
            const Eigen::Isometry3d T = toBase(p.pose);
            out << (format == "kitti" ? io::kittiLine(T) : io::tumLine(p.t, T));
        }
        io::writeFileAtomically(req.destination, out.str());
        res.success = true;
        res.message = req.destination + ": " + text(poses.size()) + " poses";
    } catch (const Error& e) {
        res.success = false;
        res.message = e.what();
    }
    return true;
}

std::string Node::addGnssPriors() {
    fix_sub_.shutdown();
    std::lock_guard<std::mutex> lock(fixes_mutex_);
    if (fixes_.empty()) return "";
    std::stable_sort(fixes_.begin(), fixes_.end(), [](const io::GnssFix& a, const io::GnssFix& b) { return a.t < b.t; });
    io::Geodetic origin;
    for (const pipeline::PositionPrior& p : pipeline::priorsFromFixes(fixes_, params_.options.slam.gnss, {}, &origin))
        pipeline_.addPositionPrior(p);
    std::ostringstream j;
    j << std::setprecision(17) << "{\"topic\": \"" << params_.gnss_topic << "\", \"fixes\": " << fixes_.size()
      << ", \"enu_origin\": [" << origin.lat << ", " << origin.lon << ", " << origin.h << "]}";
    return j.str();
}

void Node::shutdown() {
    if (shut_down_) return;
    shut_down_ = true;
    cloud_sub_.shutdown();
    queue_.close();  // the worker matches what is queued, then ends
    if (worker_.joinable()) worker_.join();
    if (params_.output_dir.empty()) return;
    if (processed_ == 0) {
        ROS_WARN_STREAM("ndtslam: no scan was matched: nothing written to " << params_.output_dir);
        return;
    }
    try {
        const std::string gnss_json = addGnssPriors();
        const pipeline::Result r = pipeline_.finish();
        pipeline::OutputOptions o;
        o.gnss_json = gnss_json;
        // run.json as `ndtslam run` writes it: the configuration as used (the sensor preset applied).
        o.run_json_head = "{\"input\": \"ros:" + params_.points_topic +
                          "\", \"config\": " + pipeline::configToJson(r.options.slam) + "}";
        pipeline::writeOutputs(params_.output_dir, r, o);
        ROS_INFO_STREAM("ndtslam: " << r.stats.scans << " scans, outputs in " << params_.output_dir);
    } catch (const Error& e) {
        ROS_ERROR_STREAM("ndtslam: " << e.what());
    }
}

}  // namespace ndtslam::ros_node
