#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::io {

// ROS1 bags, read with librosbag_storage and roscpp serialization (no ROS master, no roscore).
// Built with NDTSLAM_WITH_ROSBAG (on by default); without it every function here but
// rosbagSupported() and looksLikeBag() throws an Error saying so.
bool rosbagSupported();
// A regular file whose first bytes are "#ROSBAG V" (any extension).
bool looksLikeBag(const std::string& path);

struct BagTopic {
    std::string name, type;
    std::size_t messages = 0;
    double t0 = 0.0, t1 = 0.0;  // bag (receive) times of the first and last message
};
std::vector<BagTopic> bagTopics(const std::string& path);

struct BagScanOptions {
    std::string topic;  // empty: the only sensor_msgs/PointCloud2 topic, else an error
};
// The PointCloud2 messages of one topic as a scan sequence: times are the header stamps
// (the bag's receive time when a stamp is zero), scans are decoded on load with per-point
// times when the cloud has a time field (see decodePointCloud2).
std::unique_ptr<ScanSequence> openBagSequence(const std::string& path, const BagScanOptions& options);

// sensor_msgs/NavSatFix messages (header stamps) as GNSS fixes, without the NO_FIX ones; the
// standard deviations come from position_covariance (ENU diagonal) when its type is known.
std::vector<GnssFix> readBagNavSatFix(const std::string& path, const std::string& topic);
// nav_msgs/Odometry poses (header stamps) as they are in the message's frame.
Trajectory readBagOdometry(const std::string& path, const std::string& topic);
// Ground truth from a bag, opened once: the NavSatFix or nav_msgs/Odometry topic `topic`, or
// the only such topic when empty (else an Error listing them); `fixes` or `poses` filled by type.
struct BagGroundTruth {
    std::string topic, type;
    std::vector<GnssFix> fixes;
    Trajectory poses;
};
BagGroundTruth readBagGroundTruth(const std::string& path, const std::string& topic);

// Writes a bag (lz4 chunks) for tests and the simulator, message by message (a long drive
// does not fit in memory): PointCloud2 scans (x, y, z, intensity float32 and, when the cloud
// carries times, float32 `time` relative to the stamp), NavSatFix fixes and Odometry poses.
// The bag is written beside `path` and renamed into place by close(); a writer destroyed
// without close() removes its partial file.
class BagWriter {
public:
    explicit BagWriter(const std::string& path);
    ~BagWriter();
    BagWriter(const BagWriter&) = delete;
    BagWriter& operator=(const BagWriter&) = delete;
    void writeCloud(const std::string& topic, double stamp, const PointCloud& cloud,
                    const std::string& frame_id = "velodyne");
    void writeFix(const std::string& topic, const GnssFix& fix);
    void writeOdometry(const std::string& topic, double stamp, const Eigen::Isometry3d& pose,
                       const std::string& frame_id = "enu", const std::string& child_frame_id = "velodyne");
    void close();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::string path_;
};

}  // namespace ndtslam::io
