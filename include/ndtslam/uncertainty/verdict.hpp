#pragma once
#include <Eigen/Geometry>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/ndt/registration.hpp"

namespace ndtslam::uncertainty {

// Whether a match can be trusted, from evidence that needs no ground truth. `converged` only
// says the optimiser met its stopping rule; a local minimum meets it too.
struct VerdictConfig {
    // Share of source points that fall in a target cell at the result (overlap).
    double min_matched_fraction = 0.5;
    // Second start: the same schedule again from the result moved by this offset (metres, half
    // along x and half along y, and degrees of yaw). A spurious minimum (a stall at the guess,
    // the wrong side of a corridor) is a basin the schedule does not return to from nearby.
    double second_start_m = 1.0;
    double second_start_deg = 5.0;
    // The two starts agree when their results are this close.
    double agree_m = 0.05;
    double agree_deg = 0.25;
    // Smallest / largest eigenvalue of the result's translation Hessian block: below it a
    // direction is unconstrained (a featureless corridor) and the pose along it is a guess.
    double min_conditioning = 1e-3;
    // Share of source points closer than NdtConfig::inlier_distance_m to a target point, and
    // the median of those distances (the result's inlier_fraction, median_residual_m).
    double min_inlier_fraction = 0.6;
    double max_median_residual_m = 0.2;
};

struct Verdict {
    bool reliable = false;
    std::vector<std::string> reasons;  // why not reliable; empty when reliable
    double second_start_m = std::numeric_limits<double>::quiet_NaN();    // disagreement
    double second_start_deg = std::numeric_limits<double>::quiet_NaN();
    double conditioning = 0.0;  // smallest / largest eigenvalue of the translation Hessian
    std::string reasonText() const;  // reasons joined by "; ", "" when reliable
};

// The verdict from the match itself (its residuals need NdtConfig::compute_residual) and,
// when given, a second start's result.
Verdict judgeMatch(const ndt::RegistrationResult& match, const VerdictConfig& config,
                   const ndt::RegistrationResult* second_start = nullptr);

// One-off scan matching as `ndtslam register` does it: a coarse-to-fine schedule from the
// guess, then the verdict (with a second start when `verify`).
struct MatchConfig {
    ndt::NdtConfig ndt;  // the finest level's settings; its resolution is resolutions.back()
    // From identity on KITTI 00 pairs 1-4 frames (0.8-3.4 m) apart, 8,4,2,1 with every 4th
    // point on the coarse levels lands 98 % within 10 cm / 0.5 deg, one 1 m level 31 %
    // (bench/register_pairs), and costs less than the 1 m level alone on pairs 1 frame apart.
    std::vector<double> resolutions = {8.0, 4.0, 2.0, 1.0};
    int coarse_stride = 4;  // levels coarser than the finest see every n-th source point
    bool verify = true;
    VerdictConfig verdict;
};

// Throws Error for a setting out of its range (or a `voxel` below 0), naming it through `name`,
// which turns a setting's name (resolutions, coarse_stride, threads, epsilon, step,
// max_iterations, min_points, eigen_ratio, outlier_ratio, voxel) into the caller's: a CLI
// flag, a Python argument.
void validateMatchConfig(const MatchConfig& config, double voxel,
                         const std::function<std::string(const std::string&)>& name);

struct Match {
    ndt::RegistrationResult result;
    Verdict verdict;
    double verify_time_s = 0.0;  // the second start (result.time_s is the match alone)
};

// Throws Error naming "source" or "target" for an empty cloud or a target with no cells.
Match matchClouds(const PointCloud& source, const PointCloud& target,
                  const Eigen::Isometry3d& guess, const MatchConfig& config);

}  // namespace ndtslam::uncertainty
