#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace ndtslam {

// Our point cloud: positions as float xyz (what sensors deliver), optional per-point intensity.
// Plain vectors keep it cheap to build, slice and hand to TBB; PCL types stay behind io/.
struct PointCloud {
    std::vector<Eigen::Vector3f> points;
    std::vector<float> intensity;  // empty, or one value per point

    std::size_t size() const { return points.size(); }
    bool empty() const { return points.empty(); }
    bool hasIntensity() const { return !intensity.empty() && intensity.size() == points.size(); }
    void reserve(std::size_t n, bool with_intensity) {
        points.reserve(n);
        if (with_intensity) intensity.reserve(n);
    }
};

// Drops NaN/inf points; returns how many were dropped.
std::size_t dropNonFinite(PointCloud& cloud);

// Keeps points with min_range <= |p| <= max_range (sensor frame); returns how many were dropped.
std::size_t cropRange(PointCloud& cloud, double min_range, double max_range);

// Centroid per voxel of edge `voxel` (metres), hash map, O(n). Output order is the order in
// which voxels are first seen, so the result is deterministic. voxel <= 0 returns a copy.
PointCloud voxelDownsample(const PointCloud& cloud, double voxel);

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T);

}  // namespace ndtslam
