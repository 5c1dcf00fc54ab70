// Built when NDTSLAM_WITH_ROSBAG is off or the ROS bag libraries are missing.
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/rosbag_io.hpp"

namespace ndtslam::io {

namespace {
[[noreturn]] void unsupported(const std::string& path) {
    throw Error(path, "this ndtslam was built without ROS bag support (NDTSLAM_WITH_ROSBAG=OFF or "
                      "librosbag-storage-dev missing; scripts/setup installs it)");
}
}  // namespace

bool rosbagSupported() { return false; }
std::vector<BagTopic> bagTopics(const std::string& path) { unsupported(path); }
BagGroundTruth readBagGroundTruth(const std::string& path, const std::string&) { unsupported(path); }
std::unique_ptr<ScanSequence> openBagSequence(const std::string& path, const BagScanOptions&) { unsupported(path); }
std::vector<GnssFix> readBagNavSatFix(const std::string& path, const std::string&) { unsupported(path); }
Trajectory readBagOdometry(const std::string& path, const std::string&) { unsupported(path); }
struct BagWriter::Impl {};
BagWriter::BagWriter(const std::string& path) : path_(path) { unsupported(path); }
BagWriter::~BagWriter() = default;
void BagWriter::writeCloud(const std::string&, double, const PointCloud&, const std::string&) {}
void BagWriter::writeFix(const std::string&, const GnssFix&) {}
void BagWriter::writeOdometry(const std::string&, double, const Eigen::Isometry3d&, const std::string&,
                              const std::string&) {}
void BagWriter::close() {}

}  // namespace ndtslam::io
