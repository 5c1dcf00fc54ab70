#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace ndtslam {

// Our point cloud: positions as float xyz (what sensors deliver), optional per-point intensity
// and time. Plain vectors keep it cheap to build, slice and hand to TBB; PCL types stay behind io/.
struct PointCloud {
    std::vector<Eigen::Vector3f> points;
    std::vector<float> intensity;  // empty, or one value per point
    // Empty, or per point the time of its measurement in seconds relative to the scan's time
    // stamp (negative before it): what motion-distortion correction needs.
    std::vector<float> time;
    // Empty, or per point the laser (ring) that measured it, as the sensor numbers them.
    std::vector<std::uint16_t> ring;

    std::size_t size() const { return points.size(); }
    bool empty() const { return points.empty(); }
    bool hasIntensity() const { return !intensity.empty() && intensity.size() == points.size(); }
    bool hasTime() const { return !time.empty() && time.size() == points.size(); }
    bool hasRing() const { return !ring.empty() && ring.size() == points.size(); }
    void reserve(std::size_t n, bool with_intensity, bool with_time = false) {
        points.reserve(n);
        if (with_intensity) intensity.reserve(n);
        if (with_time) time.reserve(n);
    }
    // Appends point i of `from` with the attributes this cloud carries.
    void pushFrom(const PointCloud& from, std::size_t i) {
        points.push_back(from.points[i]);
        if (from.hasIntensity()) intensity.push_back(from.intensity[i]);
        if (from.hasTime()) time.push_back(from.time[i]);
        if (from.hasRing()) ring.push_back(from.ring[i]);
    }
};

// Drops NaN/inf points; returns how many were dropped.
std::size_t dropNonFinite(PointCloud& cloud);

// Keeps points with min_range <= |p| <= max_range (sensor frame); returns how many were dropped.
std::size_t cropRange(PointCloud& cloud, double min_range, double max_range);

// Centroid per voxel of edge `voxel` (metres), hash map, O(n); intensity and time are averaged
// too. Output order is the order in
// which voxels are first seen, so the result is deterministic. voxel <= 0 returns a copy.
PointCloud voxelDownsample(const PointCloud& cloud, double voxel);

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T);

// Voxel centroids of positions accumulated cloud by cloud, without holding the clouds: the
// same as voxelDownsample of their concatenation (positions only). With parts > 1 only the
// voxels whose key falls into `part` (key hash mod parts) are kept, so that a map too large
// for memory can be built in several passes over its clouds, each pass a disjoint share.
class VoxelCentroids {
public:
    explicit VoxelCentroids(double voxel, unsigned part = 0, unsigned parts = 1);
    ~VoxelCentroids();
    void add(const PointCloud& cloud, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity());
    // Takes back a cloud added before with the same T (a sliding window of clouds): voxels left
    // empty are dropped, and the table is compacted once they are the majority.
    void remove(const PointCloud& cloud, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity());
    // Voxels holding at least one point.
    std::size_t size() const { return counts_.size() - empty_; }
    // Centroids in the order their voxels were first seen.
    std::vector<Eigen::Vector3f> centroids() const;

private:
    void compact();
    double inv_;
    std::size_t empty_ = 0;
    unsigned part_, parts_;
    struct Index;
    std::unique_ptr<Index> index_;
    std::vector<Eigen::Vector3d> sums_;
    std::vector<int> counts_;
    std::vector<std::uint64_t> keys_;
};

}  // namespace ndtslam
