#include "ndtslam/uncertainty/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "ndtslam/core/voxel_hash.hpp"

namespace ndtslam::uncertainty {

namespace {
// Eigen-decomposition of one symmetric 3x3 block; eigenvalues below 0 (a saddle from a poor
// match) count as 0.
Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> block(const Matrix6d& H, int at) {
    const Eigen::Matrix3d B = H.block<3, 3>(at, at);
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (B + B.transpose()));
}
double ratioOf(const Eigen::Vector3d& ev) {
    const double hi = ev.maxCoeff();
    return hi > 0.0 ? std::max(0.0, ev.minCoeff()) / hi : 0.0;
}
}  // namespace

Degeneracy degeneracy(const Matrix6d& H, const DegeneracyBounds& b) {
    Degeneracy d;
    if (!H.allFinite() || H.isZero(0.0)) return d;  // no Hessian (first scan): nothing known
    const auto t = block(H, 0), r = block(H, 3);
    d.ratio_t = ratioOf(t.eigenvalues());
    d.ratio_r = ratioOf(r.eigenvalues());
    d.weakest_t = t.eigenvectors().col(0);  // ascending order: the first is the weakest
    d.degenerate = d.ratio_t < b.t || d.ratio_r < b.r;
    return d;
}

Matrix6d planeHessian(const PointCloud& cloud, double voxel, int stride) {
    const double inv = 1.0 / voxel;
    VoxelIndexMap map(cloud.size() / 8 + 16);
    struct Acc {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
        int n = 0;
    };
    std::vector<Acc> acc;
    for (std::size_t k = 0; k < cloud.size(); k += std::size_t(std::max(1, stride))) {
        const Eigen::Vector3d p = cloud.points[k].cast<double>();
        Eigen::Array3i c;
        if (!voxelCoords(p, inv, c)) continue;
        bool inserted = false;
        const std::int32_t i = map.findOrInsert(packVoxel(c.x(), c.y(), c.z()), std::int32_t(acc.size()), inserted);
        if (inserted) acc.emplace_back();
        Acc& a = acc[std::size_t(i)];
        a.sum += p;
        a.sq += p * p.transpose();
        ++a.n;
    }
    Matrix6d H = Matrix6d::Zero();
    for (const Acc& a : acc) {
        if (a.n < 10) continue;
        const Eigen::Vector3d c = a.sum / a.n;
        const Eigen::Matrix3d cov = a.sq / a.n - c * c.transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        const Eigen::Vector3d ev = es.eigenvalues();
        // A plane: thin across (a line of one laser ring is not, its normal is undefined).
        if (!(ev[0] < 0.1 * ev[1]) || !(ev[1] > 0.05 * ev[2])) continue;
        const Eigen::Vector3d n = es.eigenvectors().col(0);
        Vector6d j;
        j << n, c.cross(n);
        H += j * j.transpose();
    }
    return H;
}

namespace {
// Sum over the weak eigen directions of one block of (1 - s) v v' (0 where nothing is weak).
Eigen::Matrix3d weakProjector(const Matrix6d& H, int at, double min_ratio) {
    const auto es = block(H, at);
    const Eigen::Vector3d ev = es.eigenvalues();
    const double bound = min_ratio * ev.maxCoeff();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    if (!(bound > 0.0)) return P;
    for (int k = 0; k < 3; ++k)
        if (ev[k] < bound) {
            const double s = std::max(ev[k], 0.0) / bound;
            P += (1.0 - s) * es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose();
        }
    return P;
}
}  // namespace

Eigen::Isometry3d remapDegenerate(const Eigen::Isometry3d& matched, const Eigen::Isometry3d& predicted,
                                  const Matrix6d& H, const DegeneracyBounds& b) {
    if (!H.allFinite() || H.isZero(0.0)) return matched;
    const Eigen::Matrix3d R = matched.linear();
    const Eigen::Matrix3d Pt = weakProjector(H, 0, b.t), Pr = weakProjector(H, 3, b.r);
    Eigen::Isometry3d out = matched;
    // Translation: the difference in the sensor frame, its weak part taken from the prediction.
    const Eigen::Vector3d dt = R.transpose() * (predicted.translation() - matched.translation());
    out.translation() = matched.translation() + R * (Pt * dt);
    // Rotation: the same on the rotation vector from the match to the prediction (sensor frame).
    const Eigen::Vector3d w = logSO3(R.transpose() * predicted.linear());
    out.linear() = R * expSO3(Pr * w);
    return out;
}

Matrix6d inflateDegenerate(const Matrix6d& info, const Matrix6d& H, const Eigen::Matrix3d& R_target_edge,
                           const DegeneracyBounds& b) {
    if (!H.allFinite() || H.isZero(0.0)) return info;
    Matrix6d D = Matrix6d::Identity();
    for (int at : {0, 3}) {
        const auto es = block(H, at);
        const Eigen::Vector3d ev = es.eigenvalues();
        const double bound = (at == 0 ? b.t : b.r) * ev.maxCoeff();
        if (!(bound > 0.0)) continue;
        Eigen::Vector3d s;
        for (int k = 0; k < 3; ++k) s[k] = ev[k] < bound ? std::max(std::max(ev[k], 0.0) / bound, 1e-6) : 1.0;
        const Eigen::Matrix3d U = R_target_edge.transpose() * es.eigenvectors();  // into the edge frame
        D.block<3, 3>(at, at) = U * s.cwiseSqrt().asDiagonal() * U.transpose();
    }
    Matrix6d out = D * info * D;
    return 0.5 * (out + out.transpose());
}

Matrix6d hessianInformation(const Matrix6d& H, double scale, const Eigen::Matrix3d& R_target_edge) {
    Matrix6d J = Matrix6d::Zero();
    J.topLeftCorner<3, 3>() = R_target_edge.transpose();
    J.bottomRightCorner<3, 3>() = R_target_edge.transpose();
    Matrix6d info = scale * (J * H * J.transpose());
    info = 0.5 * (info + info.transpose());
    // Keep it positive definite where the match is degenerate (eigenvalue floor).
    const Eigen::SelfAdjointEigenSolver<Matrix6d> es(info);
    Vector6d ev = es.eigenvalues();
    const double floor = std::max(1e-9, 1e-6 * ev.maxCoeff());
    for (int k = 0; k < 6; ++k) ev[k] = std::max(ev[k], floor);
    return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

Matrix6d geometryInformation(const Matrix6d& H, double U, double C_p, const Eigen::Matrix3d& R_target_edge) {
    const double mean_t = H.topLeftCorner<3, 3>().trace() / 3.0;
    if (!H.allFinite() || !(mean_t > 0.0)) return Matrix6d::Zero();
    return hessianInformation(H, 1.0 / (C_p * C_p * std::max(U, 1e-9) * mean_t), R_target_edge);
}

}  // namespace ndtslam::uncertainty
