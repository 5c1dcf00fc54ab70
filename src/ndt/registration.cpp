// NDT scan matching (seed paper eq 1-3; maths of Magnusson 2009, ch. 6): the score with its
// gradient and Hessian, Newton with a More-Thuente line search, and the residuals of eq 4.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/ndt/line_search.hpp"
#include "registration_impl.hpp"

namespace ndtslam::ndt {

using namespace detail;

// Inlined into evaluate()'s loop, where it runs for every point of every Newton iteration.
[[gnu::always_inline]] inline bool Registration::Impl::scorePoint(const Eigen::Vector3d& x, const Eigen::Array3i& v, const ScoreTerms& k,
                                    bool want_hessian, PointTerms& p, double& cost) const {
    const std::int32_t slot = table_index.find(packVoxel(v.x(), v.y(), v.z()));
    if (slot < 0) return false;
    const std::int32_t kb = identity ? slot : table_begin[std::size_t(slot)];
    const std::int32_t ke = identity ? slot + 1 : table_begin[std::size_t(slot) + 1];
    double sum = cost;  // in a register: the same additions in the same order
    for (std::int32_t c = kb; c < ke; ++c) {
        const Gauss& cell = gauss[std::size_t(identity ? c : table_cells[std::size_t(c)])];
        const Eigen::Vector3d q = x - cell.mean;
        if (k.radius && q.squaredNorm() > k.res2) continue;
        p.found = true;
        const Eigen::Vector3d Cq = cell.inv_cov * q;
        const double ex = k.half_d2 * q.dot(Cq);
        // Far in Mahalanobis terms: e < 1e-12, nothing measurable to add (saves the exp and the
        // Hessian block for most direct7/27 neighbours).
        if (ex > kMaxExponent) continue;
        p.contributed = true;
        const double e = std::exp(-ex);
        // eq 3: the point's score in this cell is -d1 e; we minimise cost = d1 e.
        sum += k.d1 * e;
        p.best = std::max(p.best, -k.d1 * e);
        const double ae = k.a * e;
        p.gq.noalias() += ae * Cq;
        if (want_hessian) p.Hq.noalias() += ae * (cell.inv_cov - k.d2 * Cq * Cq.transpose());
    }
    cost = sum;
    return p.found;
}

namespace {

// One chunk's gradient and Hessian blocks, through the chain rule x = exp(w) y + t + dt at
// w = 0: dx/dt = I, dx/dw = -[y]x.
struct ChunkSums {
    Eigen::Matrix3d Htt = Eigen::Matrix3d::Zero(), Htr = Eigen::Matrix3d::Zero(), Hrr = Eigen::Matrix3d::Zero(),
                    Gy = Eigen::Matrix3d::Zero();
    Eigen::Vector3d gt = Eigen::Vector3d::Zero(), gr = Eigen::Vector3d::Zero();

    [[gnu::always_inline]] void add(const Eigen::Vector3d& y, const PointTerms& p, bool want_hessian) {
        gt += p.gq;
        gr += y.cross(p.gq);
        if (!want_hessian) return;
        // HY = Hq [y]x and [y]x HY through the columns / rows of [y]x (a third of the
        // multiplications of the dense products).
        const Eigen::Matrix3d& Hq = p.Hq;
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
        Gy.noalias() += p.gq * y.transpose();  // the second-derivative term, see finish()
    }

    void finish(Partial& P, bool want_hessian) {
        P.g << gt, gr;
        if (!want_hessian) return;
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

}  // namespace

Derivatives Registration::evaluate(const PointCloud& source, const Eigen::Isometry3d& T,
                                   bool want_hessian) const {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    const double inv_res = map_.inverseResolution();
    const ScoreTerms k{d1_, d2_, -d1_ * d2_, 0.5 * d2_, config_.resolution * config_.resolution,
                       config_.neighbors == NeighborSearch::Radius};
    const Impl& im = *impl_;
    const std::size_t n = source.size();
    const std::size_t nchunks = (n + kChunk - 1) / kChunk;
    std::vector<Partial> partial(nchunks);
    auto run_chunk = [&](std::size_t c) {
        Partial& P = partial[c];
        ChunkSums sums;
        const std::size_t end = std::min(n, (c + 1) * kChunk);
        for (std::size_t i = c * kChunk; i < end; ++i) {
            const Eigen::Vector3d y = R * source.points[i].cast<double>();
            const Eigen::Vector3d x = y + t;
            Eigen::Array3i v;
            if (!voxelCoords(x, inv_res, v)) continue;
            PointTerms p;
            if (!im.scorePoint(x, v, k, want_hessian, p, P.cost)) continue;
            ++P.matched;
            P.nvtl += p.best;
            if (p.contributed) sums.add(y, p, want_hessian);
        }
        sums.finish(P, want_hessian);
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

namespace {

// Newton direction on |H| (eigenvalues by magnitude): a descent direction even where the score
// is not convex, identical to plain Newton near the optimum.
Vector6d newtonStep(const Derivatives& d) {
    Eigen::SelfAdjointEigenSolver<Matrix6d> es(d.hessian);
    Vector6d lam = es.eigenvalues().cwiseAbs();
    const double lmax = std::max(lam.maxCoeff(), 1e-300);
    for (int k = 0; k < 6; ++k) lam[k] = std::max(lam[k], 1e-9 * lmax);
    const Matrix6d& V = es.eigenvectors();
    return -(V * (V.transpose() * d.gradient).cwiseQuotient(lam));
}

// The pose the line search accepted along a direction, and its derivatives.
struct LineStep {
    Eigen::Isometry3d T;
    Derivatives d;
    double step = 0.0;
};

// More-Thuente line search on phi(alpha) = cost(T (+) alpha dir); phi'(alpha) is the local
// gradient at the trial pose along dir (the update is a geodesic in alpha).
LineStep searchAlong(const Registration& reg, const PointCloud& source, const Eigen::Isometry3d& T,
                     const Derivatives& cur, const Vector6d& dir, double dphi0, double alpha0, int& evaluations) {
    const double eps = reg.config().transformation_epsilon;
    LineStep out{T, {}, 0.0};
    LineSearchConfig ls;
    ls.step_min = 0.5 * eps;
    // Below epsilon the score is dominated by points changing cells (it is piecewise smooth):
    // narrowing the bracket further only burns evaluations.
    ls.min_width = 0.5 * eps;
    ls.step_max = reg.config().step_size;
    const LineSearchResult lsr = moreThuente(cur.cost, dphi0, std::clamp(alpha0, ls.step_min, ls.step_max), ls,
                                             [&](double alpha, double& phi, double& dphi) {
                                                 out.T = applyUpdate(T, alpha * dir);
                                                 out.d = reg.evaluate(source, out.T, true);
                                                 ++evaluations;
                                                 phi = out.d.cost;
                                                 dphi = out.d.gradient.dot(dir);
                                             });
    if (lsr.step != lsr.last_evaluated_step) {
        out.T = applyUpdate(T, lsr.step * dir);
        out.d = reg.evaluate(source, out.T, true);
        ++evaluations;
    }
    out.step = lsr.step;
    return out;
}

// Eq 4's mean of the residuals, their median and the share of inliers.
void residualStats(std::vector<double> d, double inlier_distance, RegistrationResult& r) {
    if (d.empty()) return;
    double sum = 0.0;
    std::size_t inliers = 0;
    for (double v : d) {
        sum += v;
        inliers += v < inlier_distance;
    }
    r.mean_residual_m = sum / double(d.size());
    r.inlier_distance_m = inlier_distance;
    r.inlier_fraction = double(inliers) / double(d.size());
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
    r.median_residual_m = d[d.size() / 2];
}

}  // namespace

RegistrationResult Registration::align(const PointCloud& source, const Eigen::Isometry3d& guess) const {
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
        const Vector6d delta = newtonStep(cur);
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
        const LineStep next = searchAlong(*this, source, T, cur, dir, dphi0, norm, r.evaluations);
        if (next.d.cost > cur.cost) {  // no decrease possible along the direction: at the optimum
            r.converged = true;
            break;
        }
        T = next.T;
        cur = next.d;
        if (next.step < eps) {  // as PCL: the accepted step is shorter than epsilon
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
    if (config_.compute_residual) residualStats(residuals(source, T), config_.inlier_distance_m, r);
    return r;
}

}  // namespace ndtslam::ndt
