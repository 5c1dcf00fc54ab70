#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/voxel_hash.hpp"

namespace ndtslam::ndt {

// One NDT cell: mean q and inverse covariance of the points in it (eq 2).
struct Cell {
    Eigen::Vector3d mean;
    Eigen::Matrix3d inv_cov;
    Eigen::Matrix3d cov;
    int count = 0;
};

struct VoxelMapConfig {
    double resolution = 1.0;       // cell edge (m)
    int min_points_per_cell = 5;   // cells with fewer points are not used
    double min_eigen_ratio = 1e-2; // eigenvalues are raised to at least this times the largest
};

// The target's normal distributions on a hashed voxel grid.
class VoxelMap {
public:
    VoxelMap() = default;
    VoxelMap(const PointCloud& cloud, const VoxelMapConfig& config);

    const VoxelMapConfig& config() const { return config_; }
    double resolution() const { return config_.resolution; }
    double inverseResolution() const { return inv_res_; }
    std::size_t numCells() const { return cells_.size(); }
    const std::vector<Cell>& cells() const { return cells_; }

    // Cell index at integer voxel coordinates, or -1 (no cell or too few points).
    std::int32_t find(int x, int y, int z) const { return index_.find(packVoxel(x, y, z)); }
    const Cell& cell(std::int32_t i) const { return cells_[std::size_t(i)]; }

private:
    VoxelMapConfig config_;
    double inv_res_ = 1.0;
    VoxelIndexMap index_{16};
    std::vector<Cell> cells_;
};

}  // namespace ndtslam::ndt
