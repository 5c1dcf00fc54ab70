#pragma once
// Whether simulated scans behave like real ones: per-scan statistics of two sequences side by
// side (`ndtslam realism REAL SIM`). Besides the scans' shape (eval/realism.hpp): how well the
// scan's planes constrain each direction (the plane Hessian's smallest / largest eigenvalue
// per block, the degeneracy ratios), and the error of the paper's scan-to-scan NDT on each
// step against the ground truth, from zero motion and from the true previous step.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "ndtslam/eval/realism.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::sim {

struct RealismConfig {
    std::size_t scans = 60;  // this many scans of each sequence
    // The simulated scans used start at this index: a simulated drive starts from rest, and
    // the real one compared with may be at speed.
    std::size_t sim_from = 0;
    // m: both sequences voxel-downsampled before the statistics (0 = as read), so that a real
    // sequence stored downsampled (as tests/data's KITTI frames, 0.2 m) meets simulated scans
    // at the same density.
    double voxel = 0.0;
    eval::ShapeConfig shape;
};

// Per-scan (or per-step) values of one sequence.
struct SequenceStats {
    std::size_t scans = 0;
    std::vector<double> points, ground_share, linear, planar, scattered, ratio_t, ratio_r;
    std::vector<std::vector<double>> range_share;  // per range bin, per scan
    // Paper-mode NDT (PCL-like radius search, one 2 m level) of each scan onto the previous one,
    // translation error in m against the ground truth's relative motion.
    std::vector<double> step_error_zero, step_error_true_guess;
    std::vector<double> step_length;  // the true motion per step (m)
    // Per step, in the earlier scan's frame (m): the reference's motion and NDT's estimate of
    // it from zero motion.
    std::vector<Eigen::Vector3d> true_step, ndt_step;
    // The reference's roll and pitch rate over each step (|deg/s|, the sensor's x and y axes):
    // the body's ride on its suspension.
    std::vector<double> roll_rate, pitch_rate;
};

// The reference's own step noise per axis (m, 1 sigma): the part of its steps' variation that
// NDT's estimates do not share, once a cubic trend over the window (the drive's speed and
// turns) is removed from both; NDT's and the reference's errors are taken as independent.
// Near zero for an exact reference (a simulation's); NaN below 8 steps.
Eigen::Vector3d referenceStepNoise(const SequenceStats& stats);

// Statistics of scans [first, first + config.scans) of `scans`; `gt` holds the sensor poses
// (interpolated at the scan times; a scan outside it has no step error).
SequenceStats sequenceStats(const io::ScanSequence& scans, const io::Trajectory& gt,
                            const RealismConfig& config, std::size_t first = 0);

// The ground truth beside a sequence folder: gt.tum (a simulation), else KITTI's poses.txt with
// calib.txt and times.txt (LiDAR frame). Error naming the folder when there is none.
io::Trajectory folderGroundTruth(const std::string& folder);

// How close a simulated statistic must come to the real one. The tolerances are set, not
// fitted to the simulator's results: shares within 0.10 of the real share, counts and
// ratios within a factor (1.5 for points per scan, 2 for degeneracy ratios and for the median
// and 90th percentile of the NDT step errors and of the reference's roll and pitch rates). A
// real reference has errors of its own, which the simulated one lacks, so the NDT step errors
// are compared a second time with the simulated errors seen through a reference as noisy as
// the real one (referenceStepNoise; Gaussian, 20 draws per step). Informational rows (the
// step length, which is the drive's and not the sensor's, and the noise estimates) have no
// tolerance.
struct RealismTolerance {
    enum class Kind { None, Absolute, Factor } kind = Kind::None;
    double value = 0.0;
    bool both_quantiles = false;  // the 90th percentile must be within it too
};

// One row of the comparison: a statistic's median (and 90th percentile) in both, its tolerance
// and whether the simulated one is within it.
struct RealismRow {
    std::string statistic;
    eval::Spread real, simulated;
    RealismTolerance tolerance;
    bool within() const;
    std::string toleranceText() const;  // "±0.1", "×1.5", "×2 (median, p90)" or ""
    std::string verdict() const;        // "yes", "no", or "" without a tolerance
};
std::vector<RealismRow> compareRealism(const SequenceStats& real, const SequenceStats& simulated,
                                       const RealismConfig& config);

}  // namespace ndtslam::sim
