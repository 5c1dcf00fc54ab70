// NDT's target side (seed paper eq 2 cells in a lookup table), the matcher's settings and the
// coarse-to-fine levels (Magnusson 2009, ch. 6).
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "registration_impl.hpp"

namespace ndtslam::ndt {

using detail::Clock;
using detail::secondsSince;

std::string toString(NeighborSearch n) {
    switch (n) {
        case NeighborSearch::Direct1:
            return "direct1";
        case NeighborSearch::Direct7:
            return "direct7";
        case NeighborSearch::Direct27:
            return "direct27";
        case NeighborSearch::Radius:
            return "radius";
    }
    return "?";
}

NeighborSearch neighborSearchFromString(const std::string& s) {
    for (NeighborSearch n : {NeighborSearch::Direct1, NeighborSearch::Direct7,
                             NeighborSearch::Direct27, NeighborSearch::Radius})
        if (toString(n) == s) return n;
    throw Error("--neighbors",
                "unknown mode '" + s + "' (expected direct1, direct7, direct27, radius)");
}

namespace detail {

Offsets makeOffsets(NeighborSearch mode) {
    Offsets o;
    auto add = [&o](int x, int y, int z) {
        o.d[o.n][0] = x;
        o.d[o.n][1] = y;
        o.d[o.n][2] = z;
        ++o.n;
    };
    add(0, 0, 0);
    if (mode == NeighborSearch::Direct1) return o;
    add(1, 0, 0), add(-1, 0, 0), add(0, 1, 0), add(0, -1, 0), add(0, 0, 1), add(0, 0, -1);
    if (mode == NeighborSearch::Direct7) return o;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z)
                if (std::abs(x) + std::abs(y) + std::abs(z) >= 2) add(x, y, z);
    return o;
}

}  // namespace detail

void Registration::Impl::buildTable(const VoxelMap& map) {
    const std::vector<Cell>& cells = map.cells();
    gauss.resize(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) gauss[i] = {cells[i].mean, cells[i].inv_cov};
    // Pass 1: count entries per voxel. Cell c at voxel v serves the voxels v - offset.
    const double inv_res = map.inverseResolution();
    table_index = VoxelIndexMap(cells.size() * std::size_t(offsets.n) / 2 + 16);
    std::vector<std::int32_t> counts;
    counts.reserve(cells.size() * std::size_t(offsets.n) / 2 + 16);
    // Each cell's voxel, from its mean (a mean lies in its own voxel).
    std::vector<Eigen::Array3i> vox(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) voxelCoords(cells[i].mean, inv_res, vox[i]);
    // Radius mode: a cell can only be within one resolution of a point of voxel w if its mean
    // is within one resolution of w's box; the rest of the 27 are never scored, so not listed.
    const double res = map.resolution();
    auto serves = [&](std::size_t i, int k) {
        if (!radius) return true;
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double lo = (vox[i][a] - offsets.d[k][a]) * res, hi = lo + res;
            const double m = cells[i].mean[a];
            const double d = m < lo ? lo - m : (m > hi ? m - hi : 0.0);
            d2 += d * d;
        }
        return d2 <= res * res;
    };
    for (std::size_t i = 0; i < cells.size(); ++i) {
        for (int k = 0; k < offsets.n; ++k) {
            if (!serves(i, k)) continue;
            const VoxelKey key =
                packVoxel(vox[i].x() - offsets.d[k][0], vox[i].y() - offsets.d[k][1],
                          vox[i].z() - offsets.d[k][2]);
            bool inserted = false;
            const std::int32_t slot =
                table_index.findOrInsert(key, std::int32_t(counts.size()), inserted);
            if (inserted) counts.push_back(0);
            ++counts[std::size_t(slot)];
        }
    }
    // Pass 2: prefix sums, then fill in cell order (deterministic).
    table_begin.assign(counts.size() + 1, 0);
    for (std::size_t j = 0; j < counts.size(); ++j) table_begin[j + 1] = table_begin[j] + counts[j];
    table_cells.assign(std::size_t(table_begin.back()), -1);
    std::vector<std::int32_t> fill(table_begin.begin(), table_begin.end() - 1);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        for (int k = 0; k < offsets.n; ++k) {
            if (!serves(i, k)) continue;
            const std::int32_t slot = table_index.find(packVoxel(vox[i].x() - offsets.d[k][0],
                                                                 vox[i].y() - offsets.d[k][1],
                                                                 vox[i].z() - offsets.d[k][2]));
            table_cells[std::size_t(fill[std::size_t(slot)]++)] = std::int32_t(i);
        }
    }
    // Direct1 gives each cell its own slot, in cell order, unless two means fell into one voxel
    // (a mean on a voxel face, by rounding): then the table is needed.
    identity = table_cells.size() == cells.size();
    for (std::size_t j = 0; identity && j < table_cells.size(); ++j)
        identity = table_cells[j] == std::int32_t(j) && table_begin[j] == std::int32_t(j);
}

Registration::Registration(const NdtConfig& config) : config_(config), impl_(new Impl) {
    if (!(config.resolution > 0.0) || !std::isfinite(config.resolution))
        throw Error("--resolution", "must be a positive number of metres");
    if (!(config.outlier_ratio > 0.0 && config.outlier_ratio < 1.0))
        throw Error("outlier_ratio", "must be in (0, 1)");
    if (!(config.step_size > 0.0)) throw Error("step_size", "must be positive");
    if (!(config.transformation_epsilon > 0.0))
        throw Error("transformation_epsilon", "must be positive");
    if (config.max_iterations < 1) throw Error("max_iterations", "must be at least 1");
    if (config.num_threads < 1) throw Error("--threads", "must be at least 1");
    // Magnusson 2009 eq 6.8: Gaussian plus uniform outlier mixture fitted by a Gaussian.
    const double res = config.resolution;
    const double c1 = 10.0 * (1.0 - config.outlier_ratio);
    const double c2 = config.outlier_ratio / (res * res * res);
    const double d3 = -std::log(c2);
    d1_ = -std::log(c1 + c2) - d3;
    d2_ = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / d1_);
    impl_->offsets = detail::makeOffsets(config.neighbors);
    impl_->radius = config.neighbors == NeighborSearch::Radius;
    if (config.num_threads > 1) impl_->arena.reset(new tbb::task_arena(config.num_threads));
}

Registration::~Registration() = default;
Registration::Registration(Registration&&) noexcept = default;
Registration& Registration::operator=(Registration&&) noexcept = default;

void Registration::setTarget(const PointCloud& target) {
    impl_->waitTree();  // a build still running reads the old target
    const auto t0 = Clock::now();
    map_ = VoxelMap(target, VoxelMapConfig{config_.resolution, config_.min_points_per_cell,
                                           config_.min_eigen_ratio});
    if (map_.numCells() > 0) impl_->buildTable(map_);
    target_time_s_ = secondsSince(t0);
    if (map_.numCells() == 0)
        throw Error("target", "no NDT cell has " + std::to_string(config_.min_points_per_cell) +
                                  " points at resolution " + std::to_string(config_.resolution) +
                                  " m (cloud too sparse or empty)");
    impl_->kdtree.reset();
    if (config_.compute_residual) {
        impl_->target_points = target.points;
        impl_->adaptor.pts = &impl_->target_points;
        // Leaves of 48 points: the tree is rebuilt at every keyframe and queried by at most
        // residual_max_points points, so a shallow tree, quick to build, pays (bench/).
        if (impl_->arena) {
            Impl* im = impl_.get();
            im->tree_pending = true;
            im->arena->execute([im] { im->tree_build.run([im] { im->buildTree(); }); });
        } else {
            impl_->buildTree();
        }
    }
}

Levels makeLevels(const PointCloud& target, const NdtConfig& config,
                  const std::vector<double>& resolutions) {
    if (resolutions.empty()) throw Error("--resolution", "needs at least one value");
    Levels levels;
    for (std::size_t k = 0; k < resolutions.size(); ++k) {
        NdtConfig c = config;
        c.resolution = resolutions[k];
        c.compute_residual = config.compute_residual && k + 1 == resolutions.size();
        levels.push_back(std::make_unique<Registration>(c));
        levels.back()->setTarget(target);
    }
    return levels;
}

RegistrationResult alignLevels(const Levels& levels, const PointCloud& source,
                               const Eigen::Isometry3d& guess, int coarse_stride) {
    if (levels.empty()) throw Error("--resolution", "needs at least one value");
    if (coarse_stride < 1) throw Error("coarse_stride", "must be at least 1");
    // The coarse levels only have to bring the pose into the finest level's basin: every
    // coarse_stride-th source point is enough for that (an even stride, deterministic).
    PointCloud coarse;
    if (coarse_stride > 1 && levels.size() > 1) {
        coarse.points.reserve(source.size() / std::size_t(coarse_stride) + 1);
        for (std::size_t i = 0; i < source.size(); i += std::size_t(coarse_stride))
            coarse.points.push_back(source.points[i]);
    }
    RegistrationResult total;
    Eigen::Isometry3d T = guess;
    int iterations = 0, evaluations = 0;
    double time = 0.0, target_time = 0.0;
    for (std::size_t k = 0; k < levels.size(); ++k) {
        const bool sub = k + 1 < levels.size() && !coarse.empty();
        total = levels[k]->align(sub ? coarse : source, T);
        T = total.T_target_source;
        iterations += total.iterations;
        evaluations += total.evaluations;
        time += total.time_s;
        target_time += total.target_time_s;
    }
    total.iterations = iterations;
    total.evaluations = evaluations;
    total.time_s = time;
    total.target_time_s = target_time;
    return total;
}

RegistrationResult alignMultiResolution(const PointCloud& source, const PointCloud& target,
                                        const Eigen::Isometry3d& guess, const NdtConfig& config,
                                        const std::vector<double>& resolutions) {
    return alignLevels(makeLevels(target, config, resolutions), source, guess);
}

}  // namespace ndtslam::ndt
