// The match verdict: evidence that a registration result can be trusted.
#include "ndtslam/uncertainty/verdict.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::uncertainty {

namespace {

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

double translationConditioning(const Matrix6d& hessian) {
    const Eigen::Matrix3d Htt = hessian.topLeftCorner<3, 3>();
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(Htt).eigenvalues();
    const double largest = ev.cwiseAbs().maxCoeff();
    // The cost's Hessian is positive semi-definite at a minimum; a negative eigenvalue means
    // the optimiser stopped on a slope or a saddle.
    return largest > 0.0 ? ev.minCoeff() / largest : 0.0;
}

}  // namespace

std::string Verdict::reasonText() const {
    std::string out;
    for (const std::string& r : reasons) out += (out.empty() ? "" : "; ") + r;
    return out;
}

Verdict judgeMatch(const ndt::RegistrationResult& match, const VerdictConfig& config,
                   const ndt::RegistrationResult* second_start) {
    Verdict v;
    const bool residuals = match.inlier_distance_m > 0.0;
    if (residuals && match.inlier_fraction < config.min_inlier_fraction)
        v.reasons.push_back("only " + fixed(100.0 * match.inlier_fraction, 0) +
                            " % of the source points lie within " +
                            fixed(match.inlier_distance_m, 2) + " m of a target point (needs " +
                            fixed(100.0 * config.min_inlier_fraction, 0) + " %)");
    if (residuals && match.median_residual_m > config.max_median_residual_m)
        v.reasons.push_back("median distance to the target " + fixed(match.median_residual_m, 2) +
                            " m (at most " + fixed(config.max_median_residual_m, 2) + " m)");
    if (!match.converged) v.reasons.push_back("the optimiser hit its iteration limit");
    if (match.matched_fraction < config.min_matched_fraction)
        v.reasons.push_back("only " + fixed(100.0 * match.matched_fraction, 0) +
                            " % of the source points fall in a target cell (needs " +
                            fixed(100.0 * config.min_matched_fraction, 0) + " %)");
    v.conditioning = translationConditioning(match.hessian);
    if (v.conditioning < config.min_conditioning)
        v.reasons.push_back("a direction of translation is unconstrained (Hessian conditioning " +
                            fixed(v.conditioning, 5) + ")");
    if (second_start) {
        v.second_start_m = translationError(second_start->T_target_source, match.T_target_source);
        v.second_start_deg =
            rad2deg(rotationError(second_start->T_target_source, match.T_target_source));
        if (v.second_start_m > config.agree_m || v.second_start_deg > config.agree_deg)
            v.reasons.push_back("a second start " + fixed(config.second_start_m, 1) + " m / " +
                                fixed(config.second_start_deg, 0) + " deg away ends " +
                                fixed(v.second_start_m, 2) + " m / " +
                                fixed(v.second_start_deg, 2) + " deg from the result");
    }
    v.reliable = v.reasons.empty();
    return v;
}

void validateMatchConfig(const MatchConfig& config, double voxel,
                         const std::function<std::string(const std::string&)>& name) {
    const ndt::NdtConfig& n = config.ndt;
    auto require = [&](bool ok, const char* setting, const char* problem) {
        if (!ok) throw Error(name(setting), problem);
    };
    require(!config.resolutions.empty(), "resolutions", "needs at least one cell size");
    for (double r : config.resolutions) require(r > 0.0, "resolutions", "values must be positive metres");
    require(config.coarse_stride >= 1, "coarse_stride", "must be at least 1");
    require(n.num_threads >= 1, "threads", "must be at least 1");
    require(n.transformation_epsilon > 0.0, "epsilon", "must be positive metres");
    require(n.step_size > 0.0, "step", "must be positive");
    require(n.max_iterations >= 1, "max_iterations", "must be at least 1");
    require(n.min_points_per_cell >= 3, "min_points", "must be at least 3");
    require(n.min_eigen_ratio > 0.0 && n.min_eigen_ratio <= 1.0, "eigen_ratio", "must be in (0, 1]");
    require(n.outlier_ratio > 0.0 && n.outlier_ratio < 1.0, "outlier_ratio", "must be in (0, 1)");
    require(voxel >= 0.0, "voxel", "must be >= 0 (0 = no downsampling)");
}

Match matchClouds(const PointCloud& source, const PointCloud& target,
                  const Eigen::Isometry3d& guess, const MatchConfig& config) {
    if (config.resolutions.empty()) throw Error("resolutions", "needs at least one value");
    ndt::NdtConfig ndt = config.ndt;
    ndt.resolution = config.resolutions.back();
    const ndt::Levels levels = ndt::makeLevels(target, ndt, config.resolutions);
    Match m;
    m.result = ndt::alignLevels(levels, source, guess, config.coarse_stride);
    if (!config.verify) {
        m.verdict = judgeMatch(m.result, config.verdict);
        return m;
    }
    // The offset is applied in the target frame, so that it moves the source the same way
    // whatever the result's rotation.
    const Eigen::Isometry3d offset =
        poseFromXYZRPY(config.verdict.second_start_m * std::sqrt(0.5),
                       config.verdict.second_start_m * std::sqrt(0.5), 0.0, 0.0, 0.0,
                       deg2rad(config.verdict.second_start_deg));
    const ndt::RegistrationResult second =
        ndt::alignLevels(levels, source, offset * m.result.T_target_source, config.coarse_stride);
    m.verdict = judgeMatch(m.result, config.verdict, &second);
    m.verify_time_s = second.time_s - second.target_time_s;
    return m;
}

}  // namespace ndtslam::uncertainty
