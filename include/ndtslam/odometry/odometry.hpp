#pragma once
#include <Eigen/Geometry>
#include <deque>
#include <any>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/core/cloud_archive.hpp"
#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "ndtslam/odometry/ground.hpp"
#include "ndtslam/uncertainty/degeneracy.hpp"
#include "ndtslam/uncertainty/paper_model.hpp"
#include "ndtslam/uncertainty/verdict.hpp"

namespace ndtslam::odometry {

enum class Mode {
    Paper,    // the seed paper: scan-to-scan, previous scan as reference, every scan a node
    Default,  // scan-to-local-map of recent keyframes
};
Mode modeFromString(const std::string& s);  // throws Error
std::string toString(Mode m);

// OdometryConfig::deskew_azimuth's words: off (0), cw (-1), ccw (+1). Throws Error naming
// `where` for anything else.
int deskewAzimuthFromString(const std::string& s, const std::string& where = "deskew_azimuth");
std::string deskewAzimuthToString(int sign);

struct OdometryConfig {
    Mode mode = Mode::Default;
    // Preprocessing (sensor frame).
    double min_range = 1.0, max_range = 100.0;
    Eigen::Vector3d ego_box_half = Eigen::Vector3d(2.5, 1.2, 2.0);  // removed around the sensor
    bool remove_ego = true;
    // Scan downsampling (m), 0 = off. Finer than map_voxel: with both at 0.4 m default mode
    // held still setting off on a cambered street among traffic (docs/method.md).
    double voxel = 0.35;
    // KITTI's HDL-64E scans carry a known vertical-angle bias: each point is rotated upwards
    // by this angle about the horizontal axis normal to its azimuth (0.22 deg is the value
    // KITTI users apply; 0 = off).
    double vertical_correction_deg = 0.0;
    // Motion-distortion correction with the constant-velocity estimate, for scans without
    // per-point times: each point's time within the sweep from its azimuth (a spinning sensor,
    // one revolution a scan). +1 / -1: time grows with / against the azimuth; 0 = off.
    int deskew_azimuth = 0;
    // Motion-distortion correction from per-point times when a scan carries them (ROS bags
    // with a time field); takes precedence over the azimuth model for such scans.
    bool deskew_times = true;
    // Moving-object removal (the paper's future work) after preprocessing: runs the filter
    // installed with Odometry::setPointFilter (`ndtslam run` installs module urban's vehicle
    // detector: points of vehicles that moved since the previous scan are dropped). Nothing
    // happens without a filter.
    bool remove_moving = true;
    // Where the scan's plane Hessian leaves a direction weak (a tunnel), keep the prediction's
    // pose along it (uncertainty::remapDegenerate). Not in the paper: off in paper mode.
    bool remap_degenerate = true;
    // Registration: NdtConfig's defaults with a finer stopping rule, and eq 4's mean over 1000
    // points instead of 4000 (the mean moves by a few mm, and the queries cost 0.7 ms a scan
    // on KITTI; the trajectory does not depend on it).
    ndt::NdtConfig ndt = localMapNdt();
    std::vector<double> resolutions = {2.0, 1.0};         // every step
    std::vector<double> first_resolutions = {8.0, 4.0, 2.0, 1.0};  // first step: no motion estimate
    // In the every-step schedule (`resolutions`), levels coarser than the finest match every
    // coarse_stride-th scan point only: they just bring the pose into the finest level's basin.
    // With 4, matching costs a third less at the same ATE on KITTI 00 0-100 and on simulated
    // drives. The finest level sees every point (a stride of 2 there lost a simulated drive),
    // and so does the wide schedule: with 4 its 8 m level misses KITTI 07 keyframe steps.
    int coarse_stride = 4;
    // A step whose share of source points in cells falls below this fraction of the recent
    // typical share (moving average) is re-tried with first_resolutions. Relative, because the
    // typical share depends on the sensor and the scene (KITTI HDL-64: ~0.85, HDL-32E in a
    // simulated street: ~0.5).
    double reinit_min_matched = 0.75;
    // Degenerate scenes (tunnels, open fields): a scan whose plane Hessian block (translation
    // or rotation) has smallest / largest eigenvalue below these is flagged, its pose keeps the
    // constant-velocity prediction along the weak directions (uncertainty::remapDegenerate)
    // and its edge information is weakened there (uncertainty::inflateDegenerate). 0 = off.
    uncertainty::DegeneracyBounds degenerate;
    // Scans with fewer points than this (after preprocessing) are flagged; below 10 they are
    // not matched at all: the pose is the constant-velocity prediction.
    int min_points = 100;
    // Keyframes and local map: on KITTI 00 frames 0-100, 2 m / 10 keyframes had the same ATE as
    // 1 m / 20 / 0.2 m voxels (1.52 vs 1.55 m) at a third of the time; 3 m / 7 keeps the
    // window's ~20 m, lowers the median mean 3D error of 18 simulated drives from 0.140 to
    // 0.115 m (fewer keyframes chained) and the local map's cost by a third
    // (docs/method.md). Paper mode archives a scan every keyframe_distance.
    double keyframe_distance = 3.0;   // m
    double keyframe_angle_deg = 10.0;
    int local_map_keyframes = 7;
    double map_voxel = 0.4;  // local map downsampling (m)
    // z, roll and pitch from the road after each match (default mode; odometry/ground.hpp).
    GroundConfig ground;
    uncertainty::PaperModelConfig paper;
    // Whether each match can be trusted (OdometryStep::verdict); it changes no pose.
    uncertainty::VerdictConfig verdict = localMapVerdict();

    // The defaults above are default mode's. The paper's preset: scan-to-scan with PCL's NDT
    // (radius search, one 2 m level, PCL's epsilon and step), 0.2 m voxels, every scan
    // matched in full, no ground term, no deskewing, no moving-object filter.
    static OdometryConfig paperMode();
    static OdometryConfig forMode(Mode m);  // paperMode() or OdometryConfig{}

    static ndt::NdtConfig localMapNdt();
    // The local map is 0.4 m voxel centroids: a scan point on a surface lies about half a
    // voxel from the nearest one (median 0.14-0.19 m on KITTI 00 0-100), and sparse HDL-32E
    // maps leave far points without a cell or a close centroid (30 s simulated drives: median
    // up to 0.43 m, 34 % inliers, 20 % of the points in cells).
    static uncertainty::VerdictConfig localMapVerdict();
};

struct OdometryStep {
    double t = 0.0;
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();  // relative motion (edge)
    ndt::RegistrationResult registration;  // of this scan's match (empty for the first scan)
    uncertainty::PaperUncertainty uncertainty;
    // The match's verdict; the first scan (nothing to match) is reliable, a skipped one is not.
    uncertainty::Verdict verdict;
    bool keyframe = false;
    bool reinitialized = false;  // the wide schedule was tried (poor first match)
    bool deskewed = false;       // motion distortion corrected (per-point times or azimuth)
    bool degenerate = false;     // weak direction(s) in the match, or too few points
    bool skipped = false;        // fewer than 10 points: not matched, pose predicted
    double ratio_t = 1.0, ratio_r = 1.0;  // smallest / largest eigenvalue per block of:
    Matrix6d plane_hessian = Matrix6d::Zero();  // uncertainty::planeHessian of the scan (sensor frame)
    std::size_t points = 0;  // after preprocessing
    std::size_t moving_removed = 0;  // points dropped by the moving-object filter
    int moving_objects = 0;          // vehicles the filter judged moving (0 without a filter)
    int ground_matches = 0;          // scan points matched to the map's ground (0: not applied)
    double preprocess_ms = 0.0, register_ms = 0.0, map_ms = 0.0;
};

// Undistorts a scan taken while moving by `motion` (pose of the sweep end in the sweep start
// frame): point i, taken at fraction s_i of the sweep, is moved by exp((s_i - 0.5) log(motion)),
// i.e. into the frame of the sweep middle. s_i from the azimuth when `times` is empty, else
// s_i = times[i] (a fraction of the motion's interval; 0.5 = the frame the cloud ends in).
PointCloud deskew(const PointCloud& scan, const Eigen::Isometry3d& motion, int azimuth_sign,
                  const std::vector<float>& times = {});

// deskew() by per-point times (seconds from the stamp, PointCloud::time) over a motion that
// took dt seconds: into the frame at the stamp.
PointCloud deskewByTimes(const PointCloud& scan, const Eigen::Isometry3d& motion, double dt);

// Raises every point's elevation angle by `degrees` (odometry.vertical_correction_deg),
// keeping its range and azimuth.
void raiseElevations(PointCloud& cloud, double degrees);

// Drops NaN, crops range, removes the ego-vehicle box and voxel-downsamples (sensor frame).
PointCloud preprocess(const PointCloud& scan, const OdometryConfig& config);

// What process() computes from a scan alone, before it needs any state: the preprocessed
// cloud and the plane Hessian of the raw scan. A scan with per-point times is deskewed before
// preprocessing, which needs the motion estimate: its cloud is left to process().
struct PreparedScan {
    bool preprocessed = false;  // cloud holds preprocess(scan)
    PointCloud cloud;
    std::any objects;           // the object filter's detection on cloud (empty: none ran)
    Matrix6d plane_hessian = Matrix6d::Zero();
    double ms = 0.0;  // time taken
};

class Odometry {
public:
    explicit Odometry(const OdometryConfig& config);
    ~Odometry();
    // prepare() touches no state (safe on another thread while process() runs: `ndtslam run`
    // prepares the next scan while this one is matched). process() with the scan's PreparedScan
    // gives the same result as without, bit for bit.
    PreparedScan prepare(const PointCloud& scan) const;
    OdometryStep process(double t, const PointCloud& scan, const PreparedScan* prepared = nullptr);
    const OdometryConfig& config() const { return config_; }
    // What the next scan is matched against, in the odometry's world: default mode's local map
    // (the last keyframes as voxel centroids); empty in paper mode, which matches scan to scan.
    const PointCloud& localMap() const { return local_map_; }
    // Keyframes: pose (odometry) and preprocessed scan (sensor frame, positions), for loops and
    // the map. Only the last few keyframes' scans are held in full (the local map's); older
    // ones are moved into a compact archive (core/cloud_archive.hpp: 3 mm quantization), on disk
    // with setArchiveFolder. In paper mode, where every scan is a keyframe, only scans at least
    // keyframe_distance / keyframe_angle_deg from the previously kept one are archived; the
    // others have no cloud afterwards (hasKeyframeCloud false).
    std::size_t numKeyframes() const { return keyframes_.size(); }
    const Eigen::Isometry3d& keyframePose(std::size_t k) const { return keyframes_[k].pose; }
    bool hasKeyframeCloud(std::size_t k) const { return keyframes_[k].cloud || keyframes_[k].archive_id >= 0; }
    PointCloud keyframeCloud(std::size_t k) const;  // empty when it has none
    // Call before the first scan: archive old keyframe scans in an anonymous file in `folder`.
    void setArchiveFolder(const std::string& folder);

    // The moving-object filter, in two stages. detect() gets the preprocessed scan and touches
    // no state: it runs in prepare(), so on the thread that prepares the next scan. apply()
    // gets the scan deskewed (same points, same order), what detect() returned on it, the
    // motion since the previous scan and the time since it; returns the scan without moving
    // objects, and how many points it dropped. When it dropped more than the moving ones (the
    // ego too slow to tell parked from driving along), it also sets `alternative` to the scan
    // without the moving ones only; default mode then matches both and keeps the better one.
    struct PointFilter {
        std::function<std::any(const PointCloud& scan)> detect;
        std::function<PointCloud(const PointCloud& scan, const std::any& detection, const Eigen::Isometry3d& T_prev_curr,
                                 double dt, std::size_t& removed, PointCloud* alternative)>
            apply;
        std::function<int()> moving;  // vehicles the last apply() judged moving (optional)
    };
    void setPointFilter(PointFilter filter) { filter_ = std::move(filter); }

    // Moving average of the matches' share of source points in cells (< 0 before the first).
    double matchedAverage() const { return matched_average_; }

private:
    // The steps of process(), in order.
    PointCloud undistort(const PointCloud& scan, const PreparedScan& prepared, double dt, OdometryStep& s);
    void matchToPreviousScan(const PointCloud& cloud, OdometryStep& s);
    void matchToLocalMap(const PointCloud& cloud, OdometryStep& s, const ndt::Levels* map = nullptr,
                         bool wide_always = false);
    std::shared_ptr<const PointCloud> matchBothWaysWhenSlow(std::shared_ptr<const PointCloud> cloud, OdometryStep& s);
    const ndt::Levels& wideLevels();  // first_resolutions on the local map, built when first needed
    void judge(OdometryStep& s);
    void advance(OdometryStep& s, std::shared_ptr<const PointCloud> cloud);
    void rebuildLocalMap();
    void addKeyframe(const Eigen::Isometry3d& pose, std::shared_ptr<const PointCloud> cloud);
    OdometryConfig config_;
    struct Keyframe {
        Eigen::Isometry3d pose;
        std::shared_ptr<const PointCloud> cloud;  // recent keyframes only
        long archive_id = -1;                     // older ones: in archive_, or none (-1)
    };
    std::vector<Keyframe> keyframes_;
    std::unique_ptr<CloudArchive> archive_;
    Eigen::Isometry3d last_archived_pose_ = Eigen::Isometry3d::Identity();
    bool archived_any_ = false;
    // One registration per resolution on the current local map, rebuilt only when the map
    // changes (a keyframe): the voxel maps and the residual k-d tree are reused across scans.
    ndt::Levels levels_;
    ndt::Levels first_levels_;
    PointCloud moving_only_;  // the scan without the moving vehicles only (PointFilter), or empty
    // The first scan with its vehicles and its levels, while it is the map (matchBothWaysWhenSlow).
    PointCloud vehicle_cloud_;
    ndt::Levels with_vehicles_, wide_with_vehicles_;
    Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  // last T_prev_curr
    PointFilter filter_;
    double last_t_ = 0.0;
    double matched_average_ = -1.0;  // moving average of matched_fraction (< 0: none yet)
    Eigen::Isometry3d last_keyframe_pose_ = Eigen::Isometry3d::Identity();
    PointCloud local_map_;
    // Voxel centroids of the keyframes in the local map's window (default mode), kept up to
    // date as keyframes enter and leave: the same as downsampling their union, without
    // transforming and hashing the whole window again at every keyframe.
    std::unique_ptr<VoxelCentroids> window_map_;
    GroundMap ground_;  // the local map's ground planes (default mode, ground.enabled)
    std::size_t steps_ = 0;
};

}  // namespace ndtslam::odometry
