#pragma once
#include <memory>
#include <string>

namespace ndtslam::io {
class ScanSequence;
}

namespace ndtslam::app {

// The scans of INPUT: a ROS1 bag (PointCloud2 on `topic`, or the only such topic), a
// simulator folder written with --no-scans (ray cast on the fly), or a folder of scans.
std::unique_ptr<io::ScanSequence> openScans(const std::string& input, const std::string& topic = "");

}  // namespace ndtslam::app
