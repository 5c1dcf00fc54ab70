#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::io {

// A sequence of scans with times; an interface so that ROS bags can plug in later.
class ScanSequence {
public:
    virtual ~ScanSequence() = default;
    virtual std::size_t size() const = 0;
    virtual double time(std::size_t i) const = 0;
    virtual std::string name(std::size_t i) const = 0;
    virtual PointCloud load(std::size_t i) const = 0;  // throws Error naming the file
    std::vector<std::string> warnings;
    // Per-point fields of the first scan: the time field used and the ring field kept ("" none).
    std::string time_field, ring_field;
    // A folder in the KITTI odometry layout (velodyne/*.bin): the scans are KITTI's.
    bool kitti_layout = false;
};

// A folder: KITTI odometry layout (velodyne/*.bin, times.txt) or a folder of *.pcd / *.ply /
// *.bin sorted by name, with times.txt, or times in the file names (seconds, or nanoseconds
// when the numbers exceed 1e12), or else 10 Hz with a warning.
std::unique_ptr<ScanSequence> openSequence(const std::string& path);

}  // namespace ndtslam::io
