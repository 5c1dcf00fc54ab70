// ROS1 bags: open, pick the PointCloud2 topic, decode every scan; NavSatFix and Odometry.
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/rosbag_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = ndtslam::fuzz::inputFile(data, size, ".bag");
    try {
        for (const auto& t : ndtslam::io::bagTopics(path)) {
            try {
                if (t.type == "sensor_msgs/NavSatFix") ndtslam::io::readBagNavSatFix(path, t.name);
                if (t.type == "nav_msgs/Odometry") ndtslam::io::readBagOdometry(path, t.name);
                if (t.type == "sensor_msgs/PointCloud2") {
                    ndtslam::io::BagScanOptions o;
                    o.topic = t.name;
                    auto seq = ndtslam::io::openBagSequence(path, o);
                    for (std::size_t i = 0; i < seq->size() && i < 8; ++i) seq->load(i);
                }
            } catch (const ndtslam::Error&) {
            }
        }
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
