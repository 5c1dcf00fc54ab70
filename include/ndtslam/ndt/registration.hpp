#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/ndt/voxel_map.hpp"

namespace ndtslam::ndt {

// Which target cells a transformed source point is scored against.
enum class NeighborSearch {
    Direct1,   // the cell the point falls in
    Direct7,   // that cell and its 6 face neighbours
    Direct27,  // the 3x3x3 block around it
    Radius,    // every cell whose mean lies within one resolution of the point (as PCL's NDT)
};
std::string toString(NeighborSearch n);
NeighborSearch neighborSearchFromString(const std::string& s);  // throws Error on unknown

struct NdtConfig {
    double resolution = 1.0;        // cell edge (m)
    int min_points_per_cell = 5;    // eq 2 needs enough points for a covariance
    // Covariance regularisation: eigenvalue floor relative to the largest. 1e-2 as PCL: with
    // 1e-3 flat cells are so sharp that the optimum moved 2 cm / 0.25 deg off on the small_gicp
    // pair (PCL: 0.2 cm / 0.06 deg); measured in bench/ and test_ndt_vs_pcl.
    double min_eigen_ratio = 1e-2;
    double outlier_ratio = 0.55;    // Gaussian + uniform mixture, Magnusson 2009 eq 6.8
    double step_size = 0.1;         // More-Thuente step bound (m / rad), as PCL
    double transformation_epsilon = 0.01;  // stop when the accepted step is shorter
    int max_iterations = 35;
    // Direct1: the fastest mode, and the only one that meets 5 cm / 0.2 deg on every shipped
    // real pair from every tested start (see tests/test_ndt.cpp, bench/registration).
    NeighborSearch neighbors = NeighborSearch::Direct1;
    int num_threads = 1;
    bool compute_residual = true;  // mean nearest-neighbour distance after convergence (eq 4)
    // Eq 4's mean over at most this many source points (an even stride through the cloud; 0 =
    // all): a mean of 20k nearest-neighbour queries costs more than the match itself.
    int residual_max_points = 4000;
    // A source point closer than this to a target point counts as an inlier (the result's
    // inlier_fraction, a robust overlap: the mean residual follows the few far points).
    double inlier_distance_m = 0.3;
};

// Result of one registration; frames in the name: T_target_source maps source points into the
// target frame.
struct RegistrationResult {
    Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
    bool converged = false;
    int iterations = 0;
    int evaluations = 0;         // score evaluations (Newton steps plus line-search trials)
    double time_s = 0.0;         // target map build + alignment (PCL's setInputTarget + align)
    double target_time_s = 0.0;  // of which building the target map
    double score = 0.0;          // sum over points and cells of -d1 exp(-d2/2 q'C q) (eq 3)
    double nvtl = 0.0;           // nearest voxel transformation likelihood
    double mean_residual_m = 0.0;  // eq 4, U_delta: mean distance to the nearest target point
    double median_residual_m = 0.0;  // of the same distances
    double inlier_fraction = 0.0;    // share of them below inlier_distance_m
    double inlier_distance_m = 0.0;  // NdtConfig's; 0: no residuals computed
    double matched_fraction = 0.0; // share of source points that found a cell
    std::size_t num_source_points = 0;
    Matrix6d hessian = Matrix6d::Zero();  // of the cost -score at the optimum, [t, rotvec]
};

// Score, gradient and Hessian of cost(delta) = -score(T(delta)) at delta = 0, where
// T(delta) = (exp(delta_r) R, t + delta_t): a local rotation vector, no Euler angles.
struct Derivatives {
    double cost = 0.0;
    Vector6d gradient = Vector6d::Zero();
    Matrix6d hessian = Matrix6d::Zero();
    std::size_t matched_points = 0;
    double nvtl_sum = 0.0;
};

class Registration {
public:
    explicit Registration(const NdtConfig& config = {});
    ~Registration();
    Registration(Registration&&) noexcept;
    Registration& operator=(Registration&&) noexcept;

    const NdtConfig& config() const { return config_; }
    // Builds the voxel map (and, when residuals are wanted, a k-d tree) of the target.
    void setTarget(const PointCloud& target);
    const VoxelMap& map() const { return map_; }

    RegistrationResult align(const PointCloud& source,
                             const Eigen::Isometry3d& guess = Eigen::Isometry3d::Identity()) const;

    // Evaluation at T (for tests and line search); hessian=false skips the second derivatives.
    Derivatives evaluate(const PointCloud& source, const Eigen::Isometry3d& T,
                         bool hessian = true) const;
    // Eq 4: mean distance from each transformed source point to its nearest target point.
    double meanResidual(const PointCloud& source, const Eigen::Isometry3d& T) const;
    // The distances behind it: of at most residual_max_points source points (an even stride),
    // in source order. Empty when the target has no k-d tree (compute_residual off).
    std::vector<double> residuals(const PointCloud& source, const Eigen::Isometry3d& T) const;

private:
    struct Impl;
    NdtConfig config_;
    VoxelMap map_;
    double target_time_s_ = 0.0;
    double d1_ = 0.0, d2_ = 0.0;
    std::unique_ptr<Impl> impl_;
};

// Coarse-to-fine levels on one target: a registration per resolution (e.g. {4, 2, 1}); only the
// finest computes the residual. Built once, they can align many sources (a shared local map).
using Levels = std::vector<std::unique_ptr<Registration>>;
Levels makeLevels(const PointCloud& target, const NdtConfig& config,
                  const std::vector<double>& resolutions);

// Aligns at each level in turn, each from the previous result; iterations, evaluations,
// time_s and target_time_s are summed, the other fields are those of the finest level.
// Levels coarser than the finest see every coarse_stride-th source point only.
RegistrationResult alignLevels(const Levels& levels, const PointCloud& source,
                               const Eigen::Isometry3d& guess, int coarse_stride = 1);

// makeLevels + alignLevels for a one-off match.
RegistrationResult alignMultiResolution(const PointCloud& source, const PointCloud& target,
                                        const Eigen::Isometry3d& guess, const NdtConfig& config,
                                        const std::vector<double>& resolutions);

}  // namespace ndtslam::ndt
