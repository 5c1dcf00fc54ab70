#include "ndtslam/ndt/voxel_map.hpp"

#include <Eigen/Eigenvalues>
#include <string>

#include "ndtslam/core/error.hpp"

namespace ndtslam::ndt {

VoxelMap::VoxelMap(const PointCloud& cloud, const VoxelMapConfig& config) : config_(config) {
    if (!(config.resolution > 0.0) || !std::isfinite(config.resolution))
        throw Error("--resolution", "must be a positive number of metres, got " +
                                        std::to_string(config.resolution));
    if (config.min_points_per_cell < 3)
        throw Error("min_points_per_cell", "must be at least 3 (a covariance needs them)");
    inv_res_ = 1.0 / config.resolution;

    // Pass 1: sums per voxel (first-seen order keeps the map deterministic).
    struct Acc {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
        int n = 0;
        VoxelKey key = 0;
    };
    std::vector<Acc> acc;
    acc.reserve(cloud.size() / 8 + 16);
    VoxelIndexMap all(cloud.size() / 8 + 16);
    for (const auto& pf : cloud.points) {
        const Eigen::Vector3d p = pf.cast<double>();
        Eigen::Array3i c;
        if (!voxelCoords(p, inv_res_, c)) continue;
        const VoxelKey key = packVoxel(c.x(), c.y(), c.z());
        bool inserted = false;
        const std::int32_t i = all.findOrInsert(key, std::int32_t(acc.size()), inserted);
        if (inserted) {
            acc.emplace_back();
            acc.back().key = key;
        }
        Acc& a = acc[std::size_t(i)];
        a.sum += p;
        a.outer.noalias() += p * p.transpose();
        a.n += 1;
    }

    // Pass 2: mean and covariance (eq 2, 1/n as in the paper), regularised so that no
    // eigenvalue is below min_eigen_ratio of the largest (flat cells stay invertible).
    index_ = VoxelIndexMap(acc.size() + 16);
    cells_.reserve(acc.size());
    for (const Acc& a : acc) {
        if (a.n < config.min_points_per_cell) continue;
        Cell cell;
        cell.count = a.n;
        cell.mean = a.sum / a.n;
        Eigen::Matrix3d cov = a.outer / a.n - cell.mean * cell.mean.transpose();
        cov = 0.5 * (cov + cov.transpose());
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(cov);
        Eigen::Vector3d ev = es.eigenvalues();
        const double lmax = ev.maxCoeff();
        if (!(lmax > 0.0)) continue;  // all points identical: no distribution
        const double floor = config.min_eigen_ratio * lmax;
        for (int k = 0; k < 3; ++k) ev[k] = std::max(ev[k], floor);
        const Eigen::Matrix3d& V = es.eigenvectors();
        cell.cov = V * ev.asDiagonal() * V.transpose();
        cell.inv_cov = V * ev.cwiseInverse().asDiagonal() * V.transpose();
        bool ins = false;
        index_.findOrInsert(a.key, std::int32_t(cells_.size()), ins);
        cells_.push_back(cell);
    }
}

}  // namespace ndtslam::ndt
