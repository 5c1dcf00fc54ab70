#pragma once
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/graph/pose_graph.hpp"
#include "ndtslam/odometry/odometry.hpp"

namespace ndtslam::graph {

// Information of odometry edges: the paper's eq 8-10; the NDT Hessian at the optimum
// (Laplace approximation, scaled); or a fixed covariance (Autoware style).
enum class EdgeModel { Paper, Hessian, Fixed, Geometry };
EdgeModel edgeModelFromString(const std::string& s);
std::string toString(EdgeModel m);

struct LoopConfig {
    bool enabled = true;
    double min_travel = 30.0;     // m travelled since the candidate keyframe
    double max_distance = 15.0;   // m between the keyframes' positions
    int target_neighbors = 2;     // candidate keyframe +- this many build the target
    double max_residual = 0.25;   // m: mean nearest-neighbour residual after NDT
    // Share of source points in cells, as a fraction of the odometry's recent typical share
    // (that share depends on the sensor and the scene: ~0.85 on KITTI, ~0.5 simulated HDL-32E).
    double min_matched = 0.8;
    // m of travel between two attempts: along a revisited street every keyframe is a
    // candidate, and one verified loop per few metres is all the graph needs.
    double attempt_spacing = 5.0;
    std::vector<double> resolutions = {4.0, 2.0, 1.0};
    std::vector<double> yaw_guesses_deg = {0.0, 15.0, -15.0};
};

// Absolute position priors (GNSS) on keyframes, added at the end: the graph is first aligned
// to them (yaw and translation: the first scan's z axis is taken as up, as on a car), then the
// priors (Huber) anchor it and the result is in their frame (local ENU).
struct GnssConfig {
    double sigma_horizontal = 2.0, sigma_vertical = 4.0;  // m, for fixes without a covariance
    double max_gap = 0.5;        // s: a fix farther than this from the nearest scans is skipped
    double min_spread = 5.0;     // m of horizontal extent of the fixes needed to fix the heading
    double up_sigma_deg = 5.0;   // roll/pitch prior of the first keyframe (a straight drive)
};

struct SlamConfig {
    odometry::OdometryConfig odometry;
    EdgeModel edge_model = EdgeModel::Paper;
    double fixed_sigma_t = 0.05, fixed_sigma_r_deg = 0.2;  // EdgeModel::Fixed
    // EdgeModel::Hessian: information = scale x H (H of the NDT cost, which is not a negative
    // log-likelihood: the scale is provisional, 5e-3 gives about 2 cm on KITTI; to be fitted).
    double hessian_scale = 5e-3;
    // EdgeModel::Geometry: eq 9's level 1 / (C_p^2 U) in the shape of the keyframe scan's plane
    // Hessian (uncertainty::geometryInformation): weak directions weak without a bound.
    LoopConfig loop;
    // Incremental optimisation every this many keyframes (0 = only at loops and the end).
    int optimize_every = 10;
    // The 95 % radius. Default mode's is the drift model with the traffic term, as `calibrate
    // --floor 0` fits it on 72 simulated 60 s drives (6 scenarios x seeds 1-12, the scenario
    // as GROUP; scripts/fit-radius): per scenario it is closer to 95 % than the graph's scaled radius on held-out
    // drives (`ndtslam calibrate --holdout`). The graph's marginal covariance with eq 8-10's
    // edges is ~160x too wide for default mode's errors; radius95_scale, refitted on the same
    // drives, is for `radius95_per_m: 0`.
    // Scale of the radius from the marginal covariance (1 = as the graph says).
    double radius95_scale = 0.00675;
    // The drift model (radius95_per_m > 0 selects it): floor + per_m x the distance travelled
    // along the optimised trajectory. Odometry errors grow with distance (a drift), not as the
    // graph's random walk.
    double radius95_per_m = 0.00792;
    double radius95_floor_m = 0.0;
    // Traffic in the drift model: the per-metre rate times exp(gain x the mean number of
    // vehicles the moving-object filter judged moving per scan so far). Moving vehicles hide
    // and bias the scene, so drives in dense traffic drift faster (0: distance only).
    double radius95_moving_gain = 0.215;
    GnssConfig gnss;
    // The defaults above are default mode's. The paper's preset: its odometry
    // (OdometryConfig::paperMode), consecutive NDT edges only (no loop closure) and eq 9-10's
    // radius from the graph's marginal covariance as it is.
    static SlamConfig paperMode();
    static SlamConfig forMode(odometry::Mode m);  // paperMode() or SlamConfig{}
};

struct LoopRecord {
    int from = 0, to = 0;  // keyframe indices (new, old)
    bool verified = false;   // passed the NDT checks
    bool accepted = false;   // survived the graph's consistency check
    double residual_m = 0.0, matched = 0.0;
};

// Verifies a loop candidate by NDT from several yaw guesses around `guess` (T_target_source);
// returns the best registration and whether it passes the thresholds.
struct LoopCheck {
    bool ok = false;
    ndt::RegistrationResult registration;
};
LoopCheck verifyLoop(const PointCloud& source, const PointCloud& target,
                     const Eigen::Isometry3d& guess, const LoopConfig& config,
                     const ndt::NdtConfig& ndt);

// Odometry + pose graph (keyframes as nodes) + loop closure, offline.
class Slam {
public:
    explicit Slam(const SlamConfig& config);
    ~Slam();
    // `prepared`: odometry().prepare(scan), made ahead (e.g. on another thread), or null.
    odometry::OdometryStep process(double t, const PointCloud& scan,
                                   const odometry::PreparedScan* prepared = nullptr);
    // A GNSS position (local ENU, m) at time t with its covariance; used by finish().
    void addPositionPrior(double t, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance);
    // Optimises the graph; fills optimised poses for every processed scan and a 95 % position
    // radius per scan from the marginal covariances (0 where unavailable).
    void finish();
    // With priors: world (ENU) from the odometry frame of the first scan, and how many priors
    // the graph used (0 and identity without, or when they could not fix the heading).
    const Eigen::Isometry3d& T_world_odom() const { return T_world_odom_; }
    std::size_t priorsUsed() const { return priors_used_; }
    const std::string& priorNote() const { return prior_note_; }
    const std::vector<Eigen::Isometry3d>& optimized() const { return optimized_; }
    const std::vector<double>& radius95() const { return radius95_; }
    // Path length (m) along the optimised trajectory up to each scan, after finish().
    const std::vector<double>& distance() const { return distance_; }
    // Mean number of moving vehicles per matched scan up to each scan (the drift model's
    // traffic term; 0 without the moving-object filter).
    const std::vector<double>& movingMean() const { return moving_mean_; }
    const std::vector<LoopRecord>& loops() const { return loops_; }
    const PoseGraph& graph() const { return graph_; }
    const odometry::Odometry& odometry() const { return odo_; }
    void setPointFilter(odometry::Odometry::PointFilter f) { odo_.setPointFilter(std::move(f)); }
    // Old keyframe scans into an anonymous file in `folder` (before the first scan).
    void setArchiveFolder(const std::string& folder) { odo_.setArchiveFolder(folder); }
    std::size_t numKeyframes() const { return kf_scan_.size(); }
    // Live views between process() calls. The correction map <- odometry frame that the graph
    // applies to the latest scan (its keyframe's optimised pose over its odometry pose), and
    // the latest scan's 95 % radius from the drift model on the path driven so far (0 when the
    // configuration has no drift model: the graph's radius needs finish()).
    Eigen::Isometry3d liveCorrection() const;
    double liveRadius95() const;
    // Every scan's pose at the graph's keyframe poses now (what finish() computes, before it).
    std::vector<Eigen::Isometry3d> livePoses() const;
    const std::vector<double>& scanTimes() const { return scan_t_; }
    double graph_ms = 0.0, loop_ms = 0.0;

private:
    void tryLoop(int k);
    // map <- odometry frame at keyframe k: its optimised pose over its odometry pose.
    Eigen::Isometry3d correction(int k) const;
    SlamConfig config_;
    odometry::Odometry odo_;
    PoseGraph graph_;
    std::vector<Eigen::Isometry3d> odom_;   // per scan: odometry pose
    std::vector<int> scan_kf_;              // per scan: its keyframe (node)
    std::vector<std::size_t> kf_scan_;      // per keyframe: scan index
    std::vector<double> kf_travel_;         // per keyframe: path length
    double last_loop_attempt_ = -1e300;     // travel at the last loop attempt
    std::vector<Eigen::Isometry3d> optimized_;
    std::vector<double> radius95_;
    std::vector<double> distance_;
    std::vector<double> moving_mean_;  // per scan (the first and skipped scans are not matched)
    double moving_sum_ = 0.0;
    double odom_distance_ = 0.0;  // path length of the odometry so far
    std::size_t moving_matched_ = 0;
    std::vector<LoopRecord> loops_;
    bool loops_pending_ = false;  // loop edges added since the last incremental optimisation
    int last_optimized_ = 0;      // keyframe of the last incremental optimisation
    std::vector<double> scan_t_;
    struct Fix {
        double t;
        Eigen::Vector3d p;
        Eigen::Matrix3d cov;
    };
    std::vector<Fix> fixes_;
    Eigen::Isometry3d T_world_odom_ = Eigen::Isometry3d::Identity();
    std::size_t priors_used_ = 0;
    std::string prior_note_;
    void applyPriors();
};

}  // namespace ndtslam::graph
