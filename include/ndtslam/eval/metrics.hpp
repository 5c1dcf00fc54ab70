#pragma once
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::eval {

enum class Alignment { Initial, SE3, None };
Alignment alignmentFromString(const std::string& s);  // throws Error
std::string toString(Alignment a);

enum class AssociateAt { GroundTruth, Estimate };  // paper: at the (1 Hz) GT epochs

struct EvalConfig {
    Alignment alignment = Alignment::Initial;
    AssociateAt at = AssociateAt::GroundTruth;
    double max_dt = 0.5;  // s: an epoch needs estimate samples this close on both sides
    // The GT carries attitude (TUM / KITTI poses, nav_msgs/Odometry, a GNSS/INS log with roll,
    // pitch and heading). Alignment::Initial then aligns the whole first pose, as the paper's
    // "LiDAR and SPAN-CPT calibrated at the beginning of the tests" (and evo's --align_origin);
    // without attitude (GNSS positions only) it aligns the first position and the direction of
    // travel, and the estimate's first frame is taken as level.
    bool gt_attitude = true;
};

// One compared epoch (paper section 4): errors of the estimate against ground truth in the
// GT frame (ENU), split along the GT heading.
struct EpochError {
    double t = 0.0;
    Eigen::Vector3d p_est, p_gt;
    double heading = 0.0;       // GT heading (rad, from east, counter-clockwise)
    double lateral = 0.0;       // signed, horizontal, normal to the heading (left +)
    double longitudinal = 0.0;  // signed, along the heading
    double altitude = 0.0;      // signed, up
    double horizontal = 0.0;    // Euclidean 2D
    double error_3d = 0.0;      // eq 15
    // Relative pose error from the previous epoch (0 at the first): translation and rotation.
    double rpe_trans = 0.0, rpe_rot = 0.0;  // m, rad
};

struct Stats {
    double mean = 0.0, std = 0.0, rmse = 0.0, max = 0.0;
    std::size_t n = 0;
};
Stats statsOf(const std::vector<double>& values);  // std with 1/n, as the paper's tables

struct EvalResult {
    std::vector<EpochError> epochs;
    double duration_s = 0.0;
    // Of |values|. The paper's "2D" is |lateral| + |longitudinal| and its "3D" adds |altitude|
    // (Table 2: 3.44 + 3.19 = 6.64, 6.64 + 3.05 = 9.69); horizontal and error_3d are Euclidean.
    Stats lateral, longitudinal, altitude, horizontal, error_3d, paper_2d, paper_3d;
    double gradient_2d = 0.0, gradient_3d = 0.0;              // Euclidean mean / duration
    double paper_gradient_2d = 0.0, paper_gradient_3d = 0.0;  // paper mean / duration
    double ate_rmse_m = 0.0;
    // Relative pose error between consecutive epochs (evo rpe, delta 1 frame, RMSE).
    double rpe_trans_rmse_m = 0.0, rpe_rot_rmse_deg = 0.0;
    std::optional<double> kitti_t_err_pct, kitti_r_err_deg_per_100m;
    Eigen::Isometry3d T_gt_est = Eigen::Isometry3d::Identity();  // applied alignment
};

// Reliability (a radius per epoch, e.g. the paper's C_p sqrt(U)) against the true 3D error:
// coverage = share of epochs with radius >= error; over / under = mean excess of radius over
// error where it covers / of error over radius where it does not (paper section 4).
struct ReliabilityStats {
    std::size_t epochs = 0;
    double coverage = 0.0, mean_over_m = 0.0, mean_under_m = 0.0;
    Stats radius;
};
// `radius` is sampled at `times` (sorted); each epoch takes the nearest sample within max_dt.
// Epochs whose nearest sample is not > 0 (no bound there: the first scan's) are left out.
ReliabilityStats reliabilityStats(const std::vector<EpochError>& epochs,
                                  const std::vector<double>& times,
                                  const std::vector<double>& radius, double max_dt);

// Linear / SLERP interpolation of a trajectory at time t; nullopt when t is outside it or the
// neighbouring samples are more than max_dt away.
std::optional<Eigen::Isometry3d> interpolate(const io::Trajectory& tr, double t, double max_dt);

// Associates, aligns and measures. Throws Error when the time ranges do not overlap.
EvalResult evaluate(const io::Trajectory& estimate, const io::Trajectory& gt,
                    const EvalConfig& config);

// summary.json's numbers of a result, as a JSON object's text: each error component's mean, std,
// rmse and max (lateral, longitudinal, altitude, horizontal, error_3d, paper_2d, paper_3d), the
// gradients and their std, ATE, RPE and KITTI's metric (null below 100 m).
std::string metricsJson(const EvalResult& result);

// Both bounds of a run against the true error, as `eval --reliability` measures them: the
// paper's C_p sqrt(U) when `times` is not empty, the 95 % radius when any of it is > 0.
struct BoundStats {
    std::optional<ReliabilityStats> paper_bound, radius95;
};
BoundStats boundStats(const std::vector<EpochError>& epochs, const std::vector<double>& times,
                      const std::vector<double>& paper_bound, const std::vector<double>& radius95,
                      double max_dt);

// summary.json's reliability numbers as a JSON object's text: for the paper's C_p sqrt(U)
// ("reliability", "coverage", its epochs and mean over / under) and for the 95 % radius
// ("radius95", "coverage_95", mean over / under); null where a bound is not given.
std::string reliabilityJson(const BoundStats& bounds);

// The table `eval --compare` prints (markdown): a row per eval output folder, from its
// summary.json's text, with the mean errors, coverage and ATE; n/a where a summary lacks a
// number. Throws Error naming FOLDER/summary.json for text that is not a JSON object.
std::string compareTable(const std::vector<std::pair<std::string, std::string>>& folders_and_summaries);

// KITTI devkit odometry metric over 100..800 m segments (every 10th frame as first frame):
// mean translational error (%) and rotational error (deg / 100 m). nullopt when the trajectory
// is shorter than 100 m. Both trajectories must be associated pose by pose.
struct KittiMetric {
    double t_err_pct = 0.0, r_err_deg_per_100m = 0.0;
    std::size_t segments = 0;
};
std::optional<KittiMetric> kittiMetric(const std::vector<Eigen::Isometry3d>& gt,
                                       const std::vector<Eigen::Isometry3d>& est);

}  // namespace ndtslam::eval
