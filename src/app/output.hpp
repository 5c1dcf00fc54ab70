#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ndtslam::io {
class ScanSequence;
}

namespace ndtslam::app {

// The scans of INPUT: a ROS1 bag (PointCloud2 on `topic`, or the only such topic), a
// simulator folder written with --no-scans (ray cast on the fly), or a folder of scans.
std::unique_ptr<io::ScanSequence> openScans(const std::string& input, const std::string& topic = "");

// Writes all files or none: each goes to a temporary name first, then all are renamed.
// Creates `dir` if needed. Throws Error naming the path on failure.
void writeAll(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files);

// The comma-separated fields of one CSV line (no quoting; empty fields kept, a trailing one not).
std::vector<std::string> splitFields(const std::string& line);

}  // namespace ndtslam::app
