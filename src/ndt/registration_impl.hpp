#pragma once
// What the registration's files share: its private state (the cells in a lookup table, the
// residual k-d tree, the thread arena) and the reduction's chunks.
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <chrono>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

#include "ndtslam/ndt/registration.hpp"

namespace ndtslam::ndt::detail {

using Clock = std::chrono::steady_clock;
inline double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// nanoflann adaptor over our float points.
struct CloudAdaptor {
    const std::vector<Eigen::Vector3f>* pts;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][int(d)]; }
    template <class B>
    bool kdtree_get_bbox(B&) const {
        return false;
    }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                        CloudAdaptor, 3, std::uint32_t>;

// Neighbour offsets in the order: own cell, 6 faces, 20 others.
struct Offsets {
    int n = 0;
    int d[27][3];
};
inline constexpr double kMaxExponent = 27.6;  // exp(-27.6) = 1e-12
inline constexpr std::size_t kChunk = 512;    // points per reduction chunk (fixed: determinism)

// Partial sums of one chunk.
struct Partial {
    double cost = 0.0;
    Vector6d g = Vector6d::Zero();
    Matrix6d H = Matrix6d::Zero();
    std::size_t matched = 0;
    double nvtl = 0.0;
};

// The constants of eq 3's score at one resolution (Magnusson 2009 eq 6.8's d1, d2).
struct ScoreTerms {
    double d1 = 0.0, d2 = 0.0;
    double a = 0.0, half_d2 = 0.0;  // -d1 d2 (> 0), d2 / 2
    double res2 = 0.0;              // the squared resolution (radius search)
    bool radius = false;
};

// One transformed point in the cells it is scored against: the cost's gradient and Hessian
// with respect to the point, and the best cell's score (for the NVTL).
struct PointTerms {
    Eigen::Vector3d gq = Eigen::Vector3d::Zero();
    Eigen::Matrix3d Hq = Eigen::Matrix3d::Zero();
    double best = 0.0;
    bool found = false;        // some cell was in reach
    bool contributed = false;  // and added a measurable score
};

// Neighbour offsets of a mode (NeighborSearch).
Offsets makeOffsets(NeighborSearch mode);

}  // namespace ndtslam::ndt::detail

namespace ndtslam::ndt {

struct Registration::Impl {
    std::vector<Eigen::Vector3f> target_points;
    detail::CloudAdaptor adaptor{&target_points};
    std::unique_ptr<detail::KdTree> kdtree;
    std::unique_ptr<tbb::task_arena> arena;
    detail::Offsets offsets;
    bool radius = false;
    // For every voxel near the target, the cells a point in it is scored against: one hash
    // lookup per point instead of one per neighbour offset (most of which would miss).
    VoxelIndexMap table_index{16};
    std::vector<std::int32_t> table_begin;  // per table slot, offset into table_cells
    std::vector<std::int32_t> table_cells;  // indices into gauss
    bool identity = false;  // slot j holds cell j alone: the inner loop skips the table
    struct Gauss {
        Eigen::Vector3d mean;
        Eigen::Matrix3d inv_cov;
    };
    std::vector<Gauss> gauss;  // compact copy of the cells for the inner loop
    // With 2+ threads the k-d tree (needed only for eq 4, after the match) is built in the
    // background while the caller goes on, e.g. matching at a coarser level of the same map.
    tbb::task_group tree_build;
    bool tree_pending = false;

    void buildTable(const VoxelMap& map);
    // The terms of point x in voxel v; each cell's cost is added to `cost` in cell order (the
    // fixed summation order of the reduction). False when no cell is in reach.
    bool scorePoint(const Eigen::Vector3d& x, const Eigen::Array3i& v, const detail::ScoreTerms& k,
                    bool want_hessian, detail::PointTerms& p, double& cost) const;
    void buildTree() {
        kdtree.reset(new detail::KdTree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(48)));
        kdtree->buildIndex();
    }
    void waitTree() {
        if (!tree_pending) return;
        tree_pending = false;
        arena->execute([this] { tree_build.wait(); });  // rethrows what the build threw
    }
    ~Impl() {
        if (!tree_pending) return;
        try {
            waitTree();
        } catch (...) {  // nothing to report to at destruction
        }
    }
};

}  // namespace ndtslam::ndt
