// NDT scan matching (seed paper eq 1-3; maths of Magnusson 2009, ch. 6).
#include "ndtslam/ndt/registration.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>
#include <tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <nanoflann.hpp>

#include "ndtslam/core/error.hpp"
#include "ndtslam/ndt/line_search.hpp"

namespace ndtslam::ndt {

std::string toString(NeighborSearch n) {
    switch (n) {
        case NeighborSearch::Direct1: return "direct1";
        case NeighborSearch::Direct7: return "direct7";
        case NeighborSearch::Direct27: return "direct27";
        case NeighborSearch::Radius: return "radius";
    }
    return "?";
}

NeighborSearch neighborSearchFromString(const std::string& s) {
    for (NeighborSearch n : {NeighborSearch::Direct1, NeighborSearch::Direct7,
                             NeighborSearch::Direct27, NeighborSearch::Radius})
        if (toString(n) == s) return n;
    throw Error("--neighbors", "unknown mode '" + s + "' (expected direct1, direct7, direct27, radius)");
}

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// nanoflann adaptor over our float points.
struct CloudAdaptor {
    const std::vector<Eigen::Vector3f>* pts;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][int(d)]; }
    template <class B>
    bool kdtree_get_bbox(B&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3, std::uint32_t>;

// Neighbour offsets in the order: own cell, 6 faces, 20 others.
struct Offsets {
    int n = 0;
    int d[27][3];
};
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

constexpr double kMaxExponent = 27.6;  // exp(-27.6) = 1e-12
constexpr std::size_t kChunk = 512;  // points per reduction chunk (fixed: determinism)

// Partial sums of one chunk.
struct Partial {
    double cost = 0.0;
    Vector6d g = Vector6d::Zero();
    Matrix6d H = Matrix6d::Zero();
    std::size_t matched = 0;
    double nvtl = 0.0;
};

}  // namespace

struct Registration::Impl {
    std::vector<Eigen::Vector3f> target_points;
    CloudAdaptor adaptor{&target_points};
    std::unique_ptr<KdTree> kdtree;
    std::unique_ptr<tbb::task_arena> arena;
    Offsets offsets;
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
    void buildTree() {
        kdtree.reset(new KdTree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(48)));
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
            const VoxelKey key = packVoxel(vox[i].x() - offsets.d[k][0], vox[i].y() - offsets.d[k][1],
                                           vox[i].z() - offsets.d[k][2]);
            bool inserted = false;
            const std::int32_t slot = table_index.findOrInsert(key, std::int32_t(counts.size()), inserted);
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
    impl_->offsets = makeOffsets(config.neighbors);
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

Derivatives Registration::evaluate(const PointCloud& source, const Eigen::Isometry3d& T,
                                   bool want_hessian) const {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    const double inv_res = map_.inverseResolution();
    const double res2 = config_.resolution * config_.resolution;
    const bool radius = config_.neighbors == NeighborSearch::Radius;
    const Impl& im = *impl_;
    const bool identity = im.identity;
    const double a = -d1_ * d2_;  // > 0
    const double half_d2 = 0.5 * d2_;

    const std::size_t n = source.size();
    const std::size_t nchunks = (n + kChunk - 1) / kChunk;
    std::vector<Partial> partial(nchunks);

    auto run_chunk = [&](std::size_t c) {
        Partial& P = partial[c];
        // Upper blocks of the Hessian accumulated per chunk, assembled at the end.
        Eigen::Matrix3d Htt = Eigen::Matrix3d::Zero(), Htr = Eigen::Matrix3d::Zero(),
                        Hrr = Eigen::Matrix3d::Zero(), Gy = Eigen::Matrix3d::Zero();
        Eigen::Vector3d gt = Eigen::Vector3d::Zero(), gr = Eigen::Vector3d::Zero();
        const std::size_t end = std::min(n, (c + 1) * kChunk);
        for (std::size_t i = c * kChunk; i < end; ++i) {
            const Eigen::Vector3d y = R * source.points[i].cast<double>();
            const Eigen::Vector3d x = y + t;
            Eigen::Array3i v;
            if (!voxelCoords(x, inv_res, v)) continue;
            Eigen::Vector3d gq = Eigen::Vector3d::Zero();
            Eigen::Matrix3d Hq = Eigen::Matrix3d::Zero();
            double best = 0.0;
            bool found = false, contributed = false;
            const std::int32_t slot = im.table_index.find(packVoxel(v.x(), v.y(), v.z()));
            if (slot < 0) continue;
            const std::int32_t kb = identity ? slot : im.table_begin[std::size_t(slot)];
            const std::int32_t ke = identity ? slot + 1 : im.table_begin[std::size_t(slot) + 1];
            for (std::int32_t k = kb; k < ke; ++k) {
                const Impl::Gauss& cell = im.gauss[std::size_t(identity ? k : im.table_cells[std::size_t(k)])];
                const Eigen::Vector3d q = x - cell.mean;
                if (radius && q.squaredNorm() > res2) continue;
                found = true;
                const Eigen::Vector3d Cq = cell.inv_cov * q;
                const double ex = half_d2 * q.dot(Cq);
                // Far in Mahalanobis terms: e < 1e-12, nothing measurable to add (saves the
                // exp and the Hessian block for most direct7/27 neighbours).
                if (ex > kMaxExponent) continue;
                contributed = true;
                const double e = std::exp(-ex);
                // eq 3: the point's score in this cell is -d1 e; we minimise cost = d1 e.
                P.cost += d1_ * e;
                best = std::max(best, -d1_ * e);
                const double ae = a * e;
                gq.noalias() += ae * Cq;
                if (want_hessian) Hq.noalias() += ae * (cell.inv_cov - d2_ * Cq * Cq.transpose());
            }
            if (!found) continue;
            ++P.matched;
            P.nvtl += best;
            if (!contributed) continue;
            // Chain rule through x = exp(w) y + t + dt at w = 0: dx/dt = I, dx/dw = -[y]x.
            gt += gq;
            gr += y.cross(gq);
            if (want_hessian) {
                // HY = Hq [y]x and [y]x HY through the columns / rows of [y]x (a third of the
                // multiplications of the dense products).
                const double y0 = y.x(), y1 = y.y(), y2 = y.z();
                Eigen::Matrix3d HY;
                HY.col(0) = y2 * Hq.col(1) - y1 * Hq.col(2);
                HY.col(1) = y0 * Hq.col(2) - y2 * Hq.col(0);
                HY.col(2) = y1 * Hq.col(0) - y0 * Hq.col(1);
                Htt += Hq;
                Htr -= HY;
                // -= [y]x HY = [y]x' Hq [y]x with [y]x' = -[y]x
                Hrr.row(0) -= y1 * HY.row(2) - y2 * HY.row(1);
                Hrr.row(1) -= y2 * HY.row(0) - y0 * HY.row(2);
                Hrr.row(2) -= y0 * HY.row(1) - y1 * HY.row(0);
                Gy.noalias() += gq * y.transpose();  // the second-derivative term, see below
            }
        }
        P.g << gt, gr;
        if (want_hessian) {
            // Second derivative of the rotation, summed over the points:
            // sum 1/2 (gq y' + y gq') - (gq . y) I = 1/2 (Gy + Gy') - trace(Gy) I.
            Hrr += 0.5 * (Gy + Gy.transpose());
            Hrr.diagonal().array() -= Gy.trace();
            P.H.topLeftCorner<3, 3>() = Htt;
            P.H.topRightCorner<3, 3>() = Htr;
            P.H.bottomLeftCorner<3, 3>() = Htr.transpose();
            P.H.bottomRightCorner<3, 3>() = Hrr;
        }
    };

    if (impl_->arena && nchunks > 1) {
        impl_->arena->execute([&] {
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nchunks, 1),
                              [&](const tbb::blocked_range<std::size_t>& r) {
                                  for (std::size_t c = r.begin(); c != r.end(); ++c) run_chunk(c);
                              });
        });
    } else {
        for (std::size_t c = 0; c < nchunks; ++c) run_chunk(c);
    }

    // Fixed-order total: the same sums in the same order for any thread count.
    Derivatives d;
    for (const Partial& P : partial) {
        d.cost += P.cost;
        d.gradient += P.g;
        d.hessian += P.H;
        d.matched_points += P.matched;
        d.nvtl_sum += P.nvtl;
    }
    return d;
}

std::vector<double> Registration::residuals(const PointCloud& source,
                                           const Eigen::Isometry3d& T) const {
    impl_->waitTree();
    std::vector<double> out;
    if (!impl_->kdtree || source.empty()) return out;
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    const std::size_t n = source.size();
    const std::size_t m = config_.residual_max_points > 0
                              ? std::min<std::size_t>(n, std::size_t(config_.residual_max_points))
                              : n;
    out.reserve(m);
    for (std::size_t k = 0; k < m; ++k) {
        const std::size_t i = m == n ? k : (k * n) / m;  // even stride, deterministic
        const Eigen::Vector3f x = (R * source.points[i].cast<double>() + t).cast<float>();
        std::uint32_t idx = 0;
        float d2 = 0.0f;
        impl_->kdtree->knnSearch(x.data(), 1, &idx, &d2);
        out.push_back(std::sqrt(double(d2)));
    }
    return out;
}

double Registration::meanResidual(const PointCloud& source, const Eigen::Isometry3d& T) const {
    const std::vector<double> d = residuals(source, T);
    double sum = 0.0;
    for (double v : d) sum += v;
    return d.empty() ? 0.0 : sum / double(d.size());
}

RegistrationResult Registration::align(const PointCloud& source,
                                       const Eigen::Isometry3d& guess) const {
    if (map_.numCells() == 0) throw Error("target", "setTarget() was not called or gave no cells");
    if (source.empty()) throw Error("source", "empty point cloud");
    const auto t0 = Clock::now();
    RegistrationResult r;
    r.num_source_points = source.size();
    Eigen::Isometry3d T = guess;
    Derivatives cur = evaluate(source, T, true);
    r.evaluations = 1;
    const double eps = config_.transformation_epsilon;

    for (int it = 0; it < config_.max_iterations; ++it) {
        r.iterations = it + 1;
        // Newton direction on |H| (eigenvalues by magnitude): a descent direction even where
        // the score is not convex, identical to plain Newton near the optimum.
        Eigen::SelfAdjointEigenSolver<Matrix6d> es(cur.hessian);
        Vector6d lam = es.eigenvalues().cwiseAbs();
        const double lmax = std::max(lam.maxCoeff(), 1e-300);
        for (int k = 0; k < 6; ++k) lam[k] = std::max(lam[k], 1e-9 * lmax);
        const Matrix6d& V = es.eigenvectors();
        const Vector6d delta = -(V * (V.transpose() * cur.gradient).cwiseQuotient(lam));
        const double norm = delta.norm();
        if (!(norm > 0.0) || !std::isfinite(norm)) {
            r.converged = true;
            break;
        }
        // A Newton step shorter than epsilon: take it whole without a line search and stop.
        // Near the optimum the full step is what the line search would accept, and the
        // evaluation it saves is a fifth of a typical match (score, Hessian and matched share
        // are then those of the pose one tiny step before).
        if (norm < eps) {
            T = applyUpdate(T, delta);
            r.converged = true;
            break;
        }
        const Vector6d dir = delta / norm;
        const double dphi0 = cur.gradient.dot(dir);
        if (!(dphi0 < 0.0)) {
            r.converged = true;
            break;
        }
        // More-Thuente line search on phi(alpha) = cost(T (+) alpha dir); phi'(alpha) is the
        // local gradient at the trial pose along dir (the update is a geodesic in alpha).
        Derivatives trial;
        Eigen::Isometry3d T_trial = T;
        LineSearchConfig ls;
        ls.step_min = 0.5 * eps;
        // Below epsilon the score is dominated by points changing cells (it is piecewise
        // smooth): narrowing the bracket further only burns evaluations.
        ls.min_width = 0.5 * eps;
        ls.step_max = config_.step_size;
        const double alpha0 = std::clamp(norm, ls.step_min, ls.step_max);
        const LineSearchResult lsr = moreThuente(
            cur.cost, dphi0, alpha0, ls, [&](double alpha, double& phi, double& dphi) {
                T_trial = applyUpdate(T, alpha * dir);
                trial = evaluate(source, T_trial, true);
                ++r.evaluations;
                phi = trial.cost;
                dphi = trial.gradient.dot(dir);
            });
        if (lsr.step != lsr.last_evaluated_step) {
            T_trial = applyUpdate(T, lsr.step * dir);
            trial = evaluate(source, T_trial, true);
            ++r.evaluations;
        }
        if (trial.cost > cur.cost) {  // no decrease possible along the direction: at the optimum
            r.converged = true;
            break;
        }
        T = T_trial;
        cur = trial;
        if (lsr.step < eps) {  // as PCL: the accepted step is shorter than epsilon
            r.converged = true;
            break;
        }
    }
    r.T_target_source = T;
    r.time_s = secondsSince(t0) + target_time_s_;
    r.target_time_s = target_time_s_;
    r.score = -cur.cost;
    r.hessian = cur.hessian;
    r.matched_fraction = double(cur.matched_points) / double(source.size());
    r.nvtl = cur.matched_points ? cur.nvtl_sum / double(cur.matched_points) : 0.0;
    if (config_.compute_residual) {
        std::vector<double> d = residuals(source, T);
        if (!d.empty()) {
            double sum = 0.0;
            std::size_t inliers = 0;
            for (double v : d) {
                sum += v;
                inliers += v < config_.inlier_distance_m;
            }
            r.mean_residual_m = sum / double(d.size());
            r.inlier_distance_m = config_.inlier_distance_m;
            r.inlier_fraction = double(inliers) / double(d.size());
            std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
            r.median_residual_m = d[d.size() / 2];
        }
    }
    return r;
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

