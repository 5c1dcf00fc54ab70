// Seed paper eq 11-12: minimise the sum over edges of e_ij' Omega_ij e_ij.
#include "ndtslam/graph/pose_graph.hpp"

#include <ceres/ceres.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "ndtslam/core/error.hpp"

namespace ndtslam::graph {

namespace {

// e = [p_ab_est - p_ab_meas (in a's frame, then rotated as in Ceres' pose_graph_3d);
//      2 vec(q_ab_meas^-1 q_ab_est)], whitened by sqrt(information).
struct RelativePoseError {
    RelativePoseError(const Eigen::Isometry3d& T_ab, const Eigen::Matrix<double, 6, 6>& sqrt_info)
        : p_ab(T_ab.translation()), q_ab(Eigen::Quaterniond(T_ab.linear()).normalized()),
          sqrt_information(sqrt_info) {}

    template <typename T>
    bool operator()(const T* pa_ptr, const T* qa_ptr, const T* pb_ptr, const T* qb_ptr,
                    T* residual_ptr) const {
        Eigen::Map<const Eigen::Matrix<T, 3, 1>> pa(pa_ptr), pb(pb_ptr);
        Eigen::Map<const Eigen::Quaternion<T>> qa(qa_ptr), qb(qb_ptr);
        const Eigen::Quaternion<T> qa_inv = qa.conjugate();
        const Eigen::Quaternion<T> q_ab_est = qa_inv * qb;
        const Eigen::Matrix<T, 3, 1> p_ab_est = qa_inv * (pb - pa);
        const Eigen::Quaternion<T> dq = q_ab.template cast<T>() * q_ab_est.conjugate();
        Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual_ptr);
        r.template head<3>() = p_ab_est - p_ab.template cast<T>();
        r.template tail<3>() = T(2.0) * dq.vec();
        r.applyOnTheLeft(sqrt_information.template cast<T>());
        return true;
    }

    static ceres::CostFunction* create(const Eigen::Isometry3d& T_ab, const Matrix6d& sqrt_info) {
        return new ceres::AutoDiffCostFunction<RelativePoseError, 6, 3, 4, 3, 4>(
            new RelativePoseError(T_ab, sqrt_info));
    }

    const Eigen::Vector3d p_ab;
    const Eigen::Quaterniond q_ab;
    const Matrix6d sqrt_information;
};

// r = sqrt(information) (p + q lever - z): an absolute position of a point on the node.
struct PositionPriorError {
    PositionPriorError(const PositionPrior& prior, const Eigen::Matrix3d& sqrt_info)
        : lever(prior.lever), z(prior.position), sqrt_information(sqrt_info) {}
    template <typename T>
    bool operator()(const T* p_ptr, const T* q_ptr, T* residual_ptr) const {
        Eigen::Map<const Eigen::Matrix<T, 3, 1>> p(p_ptr);
        Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
        Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual_ptr);
        r = sqrt_information.template cast<T>() * (p + q * lever.template cast<T>() - z.template cast<T>());
        return true;
    }
    const Eigen::Vector3d lever, z;
    const Eigen::Matrix3d sqrt_information;
};

// r = (q^-1 e_z - up_in_node) / sigma: the world's up axis in the node frame.
struct UpPriorError {
    explicit UpPriorError(const UpPrior& u) : up(u.up_in_node.normalized()), inv_sigma(1.0 / u.sigma_rad) {}
    template <typename T>
    bool operator()(const T* q_ptr, T* residual_ptr) const {
        Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
        Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual_ptr);
        r = (q.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1)) - up.template cast<T>()) * T(inv_sigma);
        return true;
    }
    const Eigen::Vector3d up;
    const double inv_sigma;
};

Eigen::Matrix3d sqrtInformation3(const Eigen::Matrix3d& info) {
    const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (info + info.transpose()));
    if (llt.info() != Eigen::Success || !info.allFinite())
        throw Error("graph", "position prior information is not positive definite");
    return llt.matrixL().transpose();
}

Matrix6d sqrtInformation(const Matrix6d& info) {
    const Eigen::LLT<Matrix6d> llt(0.5 * (info + info.transpose()));
    if (llt.info() != Eigen::Success) throw Error("graph", "edge information is not positive definite");
    return llt.matrixL().transpose();  // U with U'U = info
}

}  // namespace

PoseGraph::PoseGraph() = default;
PoseGraph::~PoseGraph() = default;

int PoseGraph::addNode(double t, const Eigen::Isometry3d& initial) {
    poses_.push_back({initial.translation(), Eigen::Quaterniond(initial.linear()).normalized()});
    times_.push_back(t);
    return int(poses_.size()) - 1;
}

void PoseGraph::addPositionPrior(const PositionPrior& p) {
    if (p.node < 0 || p.node >= int(poses_.size())) throw Error("graph", "position prior on an unknown node");
    if (!p.position.allFinite() || !p.lever.allFinite()) throw Error("graph", "position prior with NaN");
    sqrtInformation3(p.information);  // validates
    priors_.push_back(p);
}

void PoseGraph::addUpPrior(const UpPrior& u) {
    if (u.node < 0 || u.node >= int(poses_.size())) throw Error("graph", "up prior on an unknown node");
    if (!(u.sigma_rad > 0.0) || !(u.up_in_node.norm() > 0.5)) throw Error("graph", "up prior needs sigma > 0 and a unit axis");
    up_priors_.push_back(u);
}

void PoseGraph::transformAll(const Eigen::Isometry3d& T) {
    const Eigen::Quaterniond qT(T.linear());
    for (Pose& p : poses_) {
        p.p = T * p.p;
        p.q = (qT * p.q).normalized();
    }
}

void PoseGraph::addEdge(const Edge& e) {
    if (e.i < 0 || e.j < 0 || e.i >= int(poses_.size()) || e.j >= int(poses_.size()) || e.i == e.j)
        throw Error("graph", "edge between unknown or identical nodes");
    sqrtInformation(e.information);  // validates
    edges_.push_back(e);
    active_.push_back(true);
}

Eigen::Isometry3d PoseGraph::pose(int i) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = poses_[std::size_t(i)].q.toRotationMatrix();
    T.translation() = poses_[std::size_t(i)].p;
    return T;
}

namespace {
void buildProblem(ceres::Problem& problem, std::vector<Eigen::Vector3d*>& ps,
                  std::vector<Eigen::Quaterniond*>& qs, const std::vector<Edge>& edges,
                  const std::vector<bool>& active, double loss_scale,
                  const std::vector<PositionPrior>& priors, const std::vector<UpPrior>& ups) {
    for (const PositionPrior& pr : priors) {
        ceres::LossFunction* loss = pr.robust ? new ceres::HuberLoss(loss_scale) : nullptr;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PositionPriorError, 3, 3, 4>(
                                     new PositionPriorError(pr, sqrtInformation3(pr.information))),
                                 loss, ps[std::size_t(pr.node)]->data(), qs[std::size_t(pr.node)]->coeffs().data());
    }
    for (const UpPrior& u : ups)
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<UpPriorError, 3, 4>(new UpPriorError(u)), nullptr,
                                 qs[std::size_t(u.node)]->coeffs().data());
    for (std::size_t k = 0; k < edges.size(); ++k) {
        if (!active[k]) continue;
        const Edge& e = edges[k];
        ceres::LossFunction* loss = e.robust ? new ceres::HuberLoss(loss_scale) : nullptr;
        problem.AddResidualBlock(RelativePoseError::create(e.T_i_j, sqrtInformation(e.information)),
                                 loss, ps[std::size_t(e.i)]->data(), qs[std::size_t(e.i)]->coeffs().data(),
                                 ps[std::size_t(e.j)]->data(), qs[std::size_t(e.j)]->coeffs().data());
    }
    for (std::size_t k = 0; k < qs.size(); ++k)
        if (problem.HasParameterBlock(qs[k]->coeffs().data()))
            problem.SetManifold(qs[k]->coeffs().data(), new ceres::EigenQuaternionManifold);
    // Gauge: the first pose is held constant, unless position priors anchor the graph.
    if (priors.empty() && !qs.empty() && problem.HasParameterBlock(ps[0]->data())) {
        problem.SetParameterBlockConstant(ps[0]->data());
        problem.SetParameterBlockConstant(qs[0]->coeffs().data());
    }
}
}  // namespace

OptimizeResult PoseGraph::optimize(int max_iterations) {
    OptimizeResult out;
    if (edges_.empty() && priors_.empty()) {
        out.converged = true;
        return out;
    }
    std::vector<Eigen::Vector3d*> ps;
    std::vector<Eigen::Quaterniond*> qs;
    for (Pose& p : poses_) ps.push_back(&p.p), qs.push_back(&p.q);
    const std::vector<Pose> start = poses_;
    for (bool first = true;; first = false) {
        ceres::Problem problem;
        buildProblem(problem, ps, qs, edges_, active_, loop_loss_scale, priors_, up_priors_);
        ceres::Solver::Options options;
        options.max_num_iterations = max_iterations;
        options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
        options.num_threads = 1;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        out.converged = summary.termination_type == ceres::CONVERGENCE;
        out.iterations += int(summary.iterations.size());
        if (first) out.initial_cost = summary.initial_cost;
        out.final_cost = summary.final_cost;
        for (Pose& p : poses_) p.q.normalize();
        // A loop that disagrees with the rest at the optimum is a false loop: drop the worst
        // and solve again from the start (robust loss alone still lets it bend the map).
        double worst = loop_chi2_max;
        std::size_t worst_k = edges_.size();
        for (std::size_t k = 0; k < edges_.size(); ++k) {
            if (!active_[k] || !edges_[k].robust) continue;
            const double c = chi2(edges_[k]);
            if (c > worst) worst = c, worst_k = k;
        }
        if (worst_k == edges_.size()) break;
        active_[worst_k] = false;
        ++out.rejected;
        poses_ = start;
    }
    return out;
}

namespace {
// Block diagonal of H^-1 for a sparse symmetric positive definite H (m x m, 6x6 blocks) by
// selected inversion (Takahashi, Fagan, Chen 1973): with P H P' = L D L' (AMD ordering),
// Z = (L D L')^-1 satisfies, column by column from the last,
//   Z_ij = -sum_{k in S_j} L_kj Z_ik (i in S_j),   Z_jj = 1/D_j - sum_{k in S_j} L_kj Z_kj,
// where S_j is the pattern of column j of L below the diagonal. Only entries on the pattern
// of L are needed, so the cost is sum_j |S_j|^2 instead of the m solves of a full inverse: a
// drive of 10,000 keyframes takes seconds where ceres::Covariance (one back-substitution per
// column) took hours. Returns false when H is not positive definite.
bool blockDiagonalOfInverse(const Eigen::SparseMatrix<double>& H, std::vector<Matrix6d>& blocks) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt(H);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd D = ldlt.vectorD();
    if (!(D.array() > 0.0).all()) return false;
    // The factor as stored (every entry of the symbolic pattern; converting the triangular
    // view instead would drop the numerically zero ones the recursion needs).
    const Eigen::SparseMatrix<double>& L = ldlt.matrixL().nestedExpression();
    const Eigen::Index m = H.rows();
    // Column patterns of L below the diagonal, sorted, and Z on the same pattern.
    const std::size_t ms = std::size_t(m);
    std::vector<std::vector<int>> rows(ms);
    std::vector<std::vector<double>> lval(ms), zval(ms);
    for (Eigen::Index j = 0; j < m; ++j) {
        std::vector<std::pair<int, double>> col;
        for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it)
            if (it.row() > j) col.push_back({int(it.row()), it.value()});
        std::sort(col.begin(), col.end());
        for (const auto& [r, v] : col) rows[std::size_t(j)].push_back(r), lval[std::size_t(j)].push_back(v);
        zval[std::size_t(j)].assign(col.size(), 0.0);
    }
    std::vector<double> zdiag(ms, 0.0);
    auto z = [&](int a, int b) -> double {  // Z_ab for a pair on the filled pattern
        if (a == b) return zdiag[std::size_t(a)];
        const int r = std::max(a, b), c = std::min(a, b);
        const auto& rc = rows[std::size_t(c)];
        const auto it = std::lower_bound(rc.begin(), rc.end(), r);
        return it != rc.end() && *it == r ? zval[std::size_t(c)][std::size_t(it - rc.begin())] : 0.0;
    };
    for (Eigen::Index jj = m - 1; jj >= 0; --jj) {
        const std::size_t j = std::size_t(jj);
        const auto& S = rows[j];
        const auto& Lj = lval[j];
        for (std::size_t a = 0; a < S.size(); ++a) {
            double sum = 0.0;
            for (std::size_t b = 0; b < S.size(); ++b) sum += Lj[b] * z(S[a], S[b]);
            zval[j][a] = -sum;
        }
        double d = 1.0 / D[jj];
        for (std::size_t b = 0; b < S.size(); ++b) d -= Lj[b] * zval[j][b];
        zdiag[j] = d;
    }
    // Back to the original order: H_perm(perm[a], perm[b]) = H(a, b).
    const auto& perm = ldlt.permutationP().indices();
    blocks.assign(std::size_t(m / 6), Matrix6d::Zero());
    for (Eigen::Index n = 0; n < m / 6; ++n)
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < 6; ++b) blocks[std::size_t(n)](a, b) = z(perm[6 * n + a], perm[6 * n + b]);
    return true;
}

// ceres::Covariance (SPARSE_QR) of every node's [p, q] blocks in the tangent space.
std::vector<Matrix6d> ceresCovariances(ceres::Problem& problem, const std::vector<Eigen::Vector3d*>& ps,
                                       const std::vector<Eigen::Quaterniond*>& qs, std::size_t first) {
    std::vector<Matrix6d> out;
    ceres::Covariance::Options options;
    options.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance cov(options);
    std::vector<std::pair<const double*, const double*>> blocks;
    for (std::size_t k = first; k < ps.size(); ++k) {
        if (!problem.HasParameterBlock(ps[k]->data())) continue;
        blocks.push_back({ps[k]->data(), ps[k]->data()});
        blocks.push_back({ps[k]->data(), qs[k]->coeffs().data()});
        blocks.push_back({qs[k]->coeffs().data(), qs[k]->coeffs().data()});
    }
    if (!cov.Compute(blocks, &problem)) return out;
    out.assign(ps.size(), Matrix6d::Zero());
    for (std::size_t k = first; k < ps.size(); ++k) {
        if (!problem.HasParameterBlock(ps[k]->data())) continue;
        Eigen::Matrix<double, 3, 3, Eigen::RowMajor> a, b, c;
        cov.GetCovarianceBlockInTangentSpace(ps[k]->data(), ps[k]->data(), a.data());
        cov.GetCovarianceBlockInTangentSpace(ps[k]->data(), qs[k]->coeffs().data(), b.data());
        cov.GetCovarianceBlockInTangentSpace(qs[k]->coeffs().data(), qs[k]->coeffs().data(), c.data());
        out[k].topLeftCorner<3, 3>() = a;
        out[k].topRightCorner<3, 3>() = b;
        out[k].bottomLeftCorner<3, 3>() = b.transpose();
        out[k].bottomRightCorner<3, 3>() = c;
    }
    return out;
}

}  // namespace

std::vector<Matrix6d> PoseGraph::marginalCovariances(CovarianceMethod method) const {
    std::vector<Matrix6d> out;
    if (edges_.empty() && priors_.empty()) return out;
    const std::size_t first = priors_.empty() ? 1 : 0;  // the held pose has no covariance
    std::vector<Pose> copy = poses_;
    ceres::Problem problem;
    std::vector<Eigen::Vector3d*> ps;
    std::vector<Eigen::Quaterniond*> qs;
    for (Pose& p : copy) ps.push_back(&p.p), qs.push_back(&p.q);
    buildProblem(problem, ps, qs, edges_, active_, loop_loss_scale, priors_, up_priors_);
    if (method == CovarianceMethod::Ceres) return ceresCovariances(problem, ps, qs, first);
    // The Gauss-Newton information J'J at the optimum, in the tangent space of each pose
    // ([translation, rotation] as ceres::Covariance reports it), without the held pose.
    ceres::Problem::EvaluateOptions eo;
    std::vector<std::size_t> nodes;
    for (std::size_t k = 0; k < copy.size(); ++k) {
        if (!problem.HasParameterBlock(ps[k]->data())) continue;
        eo.parameter_blocks.push_back(ps[k]->data());
        eo.parameter_blocks.push_back(qs[k]->coeffs().data());
        nodes.push_back(k);
    }
    ceres::CRSMatrix J;
    if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &J) || J.num_cols != int(6 * nodes.size()))
        return ceresCovariances(problem, ps, qs, first);
    const int skip = first == 1 && !nodes.empty() && nodes[0] == 0 ? 6 : 0;  // held: dropped
    const int cols = J.num_cols - skip;
    if (cols <= 0) return out;
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(J.values.size());
    for (int r = 0; r < J.num_rows; ++r)
        for (int e = J.rows[std::size_t(r)]; e < J.rows[std::size_t(r) + 1]; ++e)
            if (J.cols[std::size_t(e)] >= skip) trip.emplace_back(r, J.cols[std::size_t(e)] - skip, J.values[std::size_t(e)]);
    Eigen::SparseMatrix<double> Js(J.num_rows, cols);
    Js.setFromTriplets(trip.begin(), trip.end());
    // Each node's 6x6 block is made structurally dense (explicit zeros where J'J has none):
    // the recursion only yields entries on the pattern, and the marginals need whole blocks.
    std::vector<Eigen::Triplet<double>> diag;
    for (int c = 0; c < cols; ++c)
        for (int d = (c / 6) * 6; d < (c / 6) * 6 + 6; ++d) diag.emplace_back(c, d, 0.0);
    Eigen::SparseMatrix<double> Hd(cols, cols);
    Hd.setFromTriplets(diag.begin(), diag.end());
    const Eigen::SparseMatrix<double> H = Eigen::SparseMatrix<double>(Js.transpose() * Js) + Hd;
    std::vector<Matrix6d> blocks;
    if (!blockDiagonalOfInverse(H, blocks)) return out;
    out.assign(copy.size(), Matrix6d::Zero());
    for (std::size_t b = 0; b < blocks.size(); ++b) out[nodes[b + (skip ? 1 : 0)]] = blocks[b];
    return out;
}

double PoseGraph::chi2(const Edge& e) const {
    const Pose& a = poses_[std::size_t(e.i)];
    const Pose& b = poses_[std::size_t(e.j)];
    const RelativePoseError f(e.T_i_j, sqrtInformation(e.information));
    Eigen::Matrix<double, 6, 1> r;
    f(a.p.data(), a.q.coeffs().data(), b.p.data(), b.q.coeffs().data(), r.data());
    return r.squaredNorm();
}

double radius95(const Eigen::Matrix3d& P) {
    const double chi2_3_95 = 7.814727903251178;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (P + P.transpose()));
    return std::sqrt(chi2_3_95 * std::max(0.0, es.eigenvalues().maxCoeff()));
}

}  // namespace ndtslam::graph
