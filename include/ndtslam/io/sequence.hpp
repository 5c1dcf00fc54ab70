#pragma once
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::io {

// A sequence of scans with times: folders, bags, the simulator's replay, or scans in memory.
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
    // A folder in the KITTI odometry layout (velodyne/*.bin), not a simulated drive: the scans
    // are KITTI's.
    bool kitti_layout = false;
};

// A folder: KITTI odometry layout (velodyne/*.bin, times.txt) or a folder of *.pcd / *.ply /
// *.bin sorted by name, with times.txt, or times in the file names (seconds, or nanoseconds
// when the numbers exceed 1e12), or else 10 Hz with a warning.
std::unique_ptr<ScanSequence> openSequence(const std::string& path);

// A ROS1 bag (PointCloud2 on `topic`, or the only such topic) or a folder (openSequence).
// Throws Error naming --topic when a topic is given for a folder.
std::unique_ptr<ScanSequence> openScans(const std::string& input, const std::string& topic = "");

// Scans held in memory, with their times (strictly increasing) and optional names.
class MemorySequence : public ScanSequence {
public:
    MemorySequence(std::vector<PointCloud> scans, std::vector<double> times,
                   std::vector<std::string> names = {});
    std::size_t size() const override { return scans_.size(); }
    double time(std::size_t i) const override { return times_.at(i); }
    std::string name(std::size_t i) const override;
    PointCloud load(std::size_t i) const override { return scans_.at(i); }

private:
    std::vector<PointCloud> scans_;
    std::vector<double> times_;
    std::vector<std::string> names_;
};

}  // namespace ndtslam::io
