// LiDAR odometry: the paper's scan-to-scan NDT (section 2) and a scan-to-local-map default.
#include "ndtslam/odometry/odometry.hpp"

#include <chrono>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/uncertainty/degeneracy.hpp"

namespace ndtslam::odometry {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

Odometry::Odometry(const OdometryConfig& config) : config_(config), archive_(std::make_unique<CloudArchive>()) {
    if (config.resolutions.empty() || config.first_resolutions.empty())
        throw Error("resolutions", "need at least one NDT resolution");
    if (!(config.max_range > config.min_range)) throw Error("max_range", "must exceed min_range");
    if (config.local_map_keyframes < 1) throw Error("local_map_keyframes", "must be at least 1");
    if (config.coarse_stride < 1) throw Error("coarse_stride", "must be at least 1");
}
Odometry::~Odometry() = default;

void Odometry::setArchiveFolder(const std::string& folder) {
    if (!keyframes_.empty()) throw Error("keyframe archive", "must be set before the first scan");
    archive_ = std::make_unique<CloudArchive>(folder);
}

PointCloud Odometry::keyframeCloud(std::size_t k) const {
    const Keyframe& kf = keyframes_.at(k);
    if (kf.cloud) {
        PointCloud out;
        out.points = kf.cloud->points;
        return out;
    }
    return kf.archive_id >= 0 ? archive_->get(std::size_t(kf.archive_id)) : PointCloud{};
}

void Odometry::addKeyframe(const Eigen::Isometry3d& pose, std::shared_ptr<const PointCloud> cloud) {
    const bool windowed = config_.mode == Mode::Default && config_.map_voxel > 0.0;
    if (windowed) {
        if (!window_map_) window_map_ = std::make_unique<VoxelCentroids>(config_.map_voxel);
        window_map_->add(*cloud, pose);
    }
    keyframes_.push_back({pose, std::move(cloud), -1});
    // The local map (default mode) or the reference scan (paper mode) needs the last few in
    // full; the one that just left that window goes into the archive.
    const std::size_t window = config_.mode == Mode::Default ? std::size_t(config_.local_map_keyframes) : 1;
    if (keyframes_.size() <= window) return;
    Keyframe& old = keyframes_[keyframes_.size() - window - 1];
    if (!old.cloud) return;
    if (windowed) window_map_->remove(*old.cloud, old.pose);
    bool keep = true;
    if (config_.mode == Mode::Paper && archived_any_) {
        const Eigen::Isometry3d d = last_archived_pose_.inverse() * old.pose;
        keep = d.translation().norm() >= config_.keyframe_distance ||
               rad2deg(Eigen::AngleAxisd(d.linear()).angle()) >= config_.keyframe_angle_deg;
    }
    if (keep) {
        old.archive_id = long(archive_->put(*old.cloud));
        last_archived_pose_ = old.pose;
        archived_any_ = true;
    }
    old.cloud.reset();
}

void Odometry::rebuildLocalMap() {
    if (window_map_) {
        local_map_.points = window_map_->centroids();
    } else {  // map_voxel 0: the window's points as they are
        PointCloud all;
        const std::size_t n = keyframes_.size(), k = std::size_t(config_.local_map_keyframes);
        for (std::size_t i = n > k ? n - k : 0; i < n; ++i) {
            const PointCloud w = transformed(*keyframes_[i].cloud, keyframes_[i].pose);
            all.points.insert(all.points.end(), w.points.begin(), w.points.end());
        }
        local_map_ = std::move(all);
    }
    levels_ = ndt::makeLevels(local_map_, config_.ndt, config_.resolutions);
    if (keyframes_.size() >= 2) {  // the first scan's vehicles are no map any more
        vehicle_cloud_ = PointCloud{};
        with_vehicles_.clear();
        wide_with_vehicles_.clear();
    }
    if (config_.ground.enabled) ground_ = GroundMap(local_map_.points, config_.ground);
    first_levels_.clear();  // the wide schedule is built when needed
}

namespace {
// The local map is shared across scans: report the alignment time only.
ndt::RegistrationResult alignShared(const ndt::Levels& levels, const PointCloud& source,
                                    const Eigen::Isometry3d& guess, int coarse_stride) {
    ndt::RegistrationResult r = ndt::alignLevels(levels, source, guess, coarse_stride);
    r.time_s -= r.target_time_s;
    return r;
}
}  // namespace

PreparedScan Odometry::prepare(const PointCloud& scan) const {
    const auto t0 = Clock::now();
    PreparedScan p;
    // Scans with per-point times are deskewed before downsampling (see process()).
    if (!(config_.deskew_times && scan.hasTime())) {
        p.cloud = preprocess(scan, config_);
        p.preprocessed = true;
        if (config_.remove_moving && filter_.detect) p.objects = filter_.detect(p.cloud);
    }
    p.plane_hessian = uncertainty::planeHessian(scan);
    p.ms = msSince(t0);
    return p;
}

// Constant-velocity deskew once a velocity exists (after the second scan), then the moving
// objects out. Per-point times (seconds from the stamp) move each point into the sensor frame
// at the stamp, so the pose refers to the stamp; done before downsampling, where a voxel could
// mix both ends of a sweep.
PointCloud Odometry::undistort(const PointCloud& scan, const PreparedScan& prepared, double dt, OdometryStep& s) {
    PointCloud pre;
    const bool by_time = config_.deskew_times && scan.hasTime() && steps_ >= 2 && dt > 0.0;
    if (by_time) {
        pre = preprocess(deskewByTimes(scan, velocity_, dt), config_);
        s.deskewed = true;
    } else {
        pre = prepared.preprocessed ? prepared.cloud : preprocess(scan, config_);
        if (config_.deskew_azimuth != 0 && steps_ >= 2) {
            pre = deskew(pre, velocity_, config_.deskew_azimuth);
            s.deskewed = true;
        }
    }
    // Moving vehicles out, on the downsampled (and deskewed) scan: a tenth of the raw points.
    if (config_.remove_moving && filter_.detect && filter_.apply) {
        const bool detected = !by_time && prepared.preprocessed && prepared.objects.has_value();
        pre = filter_.apply(pre, detected ? prepared.objects : filter_.detect(pre), velocity_, dt, s.moving_removed,
                            &moving_only_);
        if (filter_.moving) s.moving_objects = filter_.moving();
    }
    return pre;
}

// Paper mode: reference = the last matched scan (every scan is a keyframe; the previous one
// unless it was skipped), guess = constant velocity.
void Odometry::matchToPreviousScan(const PointCloud& cloud, OdometryStep& s) {
    const std::vector<double>& res = steps_ == 1 ? config_.first_resolutions : config_.resolutions;
    const Eigen::Isometry3d& ref = keyframes_.back().pose;
    const bool ref_is_last = ref.matrix() == last_pose_.matrix();
    const Eigen::Isometry3d guess = ref_is_last ? velocity_ : ref.inverse() * last_pose_ * velocity_;
    s.registration = ndt::alignMultiResolution(cloud, *keyframes_.back().cloud, guess, config_.ndt, res);
    s.T_world_sensor = ref * s.registration.T_target_source;
    s.keyframe = true;
}

// Default mode: the scan against the local map from the constant-velocity prediction, the wide
// schedule where there is no motion estimate yet or the match was poor, then the road.
void Odometry::matchToLocalMap(const PointCloud& cloud, OdometryStep& s, const ndt::Levels* map, bool wide_always) {
    const Eigen::Isometry3d guess = last_pose_ * velocity_;
    const ndt::Levels& fine = map ? *map : levels_;
    // Laser rings on the road pull NDT towards the pose of the scan that made the map's rings
    // (GroundConfig::ndt_ground_band): none of the ground while the map is the first scan
    // alone, every ndt_ground_stride-th ground point afterwards.
    PointCloud above;
    const bool first_map = keyframes_.size() < 2;
    const GroundConfig& gc = config_.ground;
    const bool no_ground = gc.enabled && gc.ndt_ground_band > 0.0 && (first_map || gc.ndt_ground_stride > 1);
    if (no_ground) above = withoutGround(cloud, gc.cell, gc.ndt_ground_band, first_map ? 0 : gc.ndt_ground_stride);
    const bool use_above = no_ground && above.size() >= std::size_t(std::max(10, config_.min_points));
    const PointCloud& source = use_above ? above : cloud;
    // Another map than the local one is a first scan with its vehicles: its own wide levels.
    auto wide = [&]() -> const ndt::Levels& {
        if (!map) return wideLevels();
        if (wide_with_vehicles_.empty())
            wide_with_vehicles_ = ndt::makeLevels(vehicle_cloud_, config_.ndt, config_.first_resolutions);
        return wide_with_vehicles_;
    };
    if (steps_ == 1) {  // no motion estimate yet: the wide coarse-to-fine basin
        s.registration = alignShared(wide(), source, guess, 1);
    } else {
        s.registration = alignShared(fine, source, guess, config_.coarse_stride);
        // A poor match (few points in cells, or no convergence) means the prediction was off
        // (a turn at keyframe rate, a stop): retry with the wide schedule from the prediction
        // and from no motion, keep the most likely (NVTL at the finest level).
        if (wide_always || s.registration.matched_fraction < config_.reinit_min_matched * matched_average_ ||
            !s.registration.converged) {
            for (const Eigen::Isometry3d& g : {guess, last_pose_}) {
                const ndt::RegistrationResult r = alignShared(wide(), source, g, 1);
                if (r.nvtl > s.registration.nvtl) s.registration = r;
            }
            s.reinitialized = true;
        }
    }
    s.T_world_sensor = s.registration.T_target_source;
    if (use_above && first_map) {
        // Walls and objects alone leave z, roll and pitch weak: those come from the
        // prediction, and the road sets them below.
        const Eigen::Vector3d a = rpyFromRotation(s.T_world_sensor.linear()), b = rpyFromRotation(guess.linear());
        const Eigen::Vector3d p = s.T_world_sensor.translation();
        s.T_world_sensor = poseFromXYZRPY(p.x(), p.y(), guess.translation().z(), b.x(), b.y(), a.z());
    }
    if (gc.enabled) {
        const GroundFit g = refineOnGround(ground_, cloud, s.T_world_sensor, gc);
        if (g.applied) {
            s.T_world_sensor = g.T_world_sensor;
            s.ground_matches = g.matches;
        }
    }
}

// While the ego is slow the filter drops every vehicle, parked ones too (PointFilter). Where
// parked cars are most of the street's structure that stalls the match at zero motion, and
// where vehicles drive along with the ego keeping them does: so both are matched, and the pose
// the scan without any vehicle fits better (NVTL at the finest level) is kept; the one with the
// parked cars unless it is clearly worse.
std::shared_ptr<const PointCloud> Odometry::matchBothWaysWhenSlow(std::shared_ptr<const PointCloud> cloud,
                                                                  OdometryStep& s) {
    OdometryStep with_parked = s;
    const bool both = moving_only_.size() > cloud->size() && !levels_.empty();
    // The matched fraction that flags a poor match comes from the steps kept, which may be the
    // other way's: here the wide schedule is tried every time.
    matchToLocalMap(*cloud, s, nullptr, both);
    if (!both) return cloud;
    auto alternative = std::make_shared<const PointCloud>(std::move(moving_only_));
    moving_only_ = PointCloud{};
    // While the map is the first scan alone, the parked cars are matched to that scan's own.
    const bool first_map = keyframes_.size() < 2 && !vehicle_cloud_.empty();
    if (first_map && with_vehicles_.empty())
        with_vehicles_ = ndt::makeLevels(vehicle_cloud_, config_.ndt, config_.resolutions);
    matchToLocalMap(*alternative, with_parked, first_map ? &with_vehicles_ : nullptr);
    // Scored without the road too: its rings favour the pose of the scan that made the map.
    const GroundConfig& gc = config_.ground;
    const PointCloud judge = gc.ndt_ground_band > 0.0 ? withoutGround(*cloud, gc.cell, gc.ndt_ground_band) : *cloud;
    const ndt::Registration& finest = *levels_.back();
    const double n = double(std::max<std::size_t>(1, judge.size()));
    const double without = finest.evaluate(judge, s.T_world_sensor, false).nvtl_sum / n;
    const double with = finest.evaluate(judge, with_parked.T_world_sensor, false).nvtl_sum / n;
    if (with < without - 0.01 * std::abs(without)) return cloud;
    with_parked.moving_removed = s.moving_removed - std::min(s.moving_removed, alternative->size() - cloud->size());
    with_parked.points = alternative->size();
    s = with_parked;
    return alternative;
}

const ndt::Levels& Odometry::wideLevels() {
    if (first_levels_.empty()) first_levels_ = ndt::makeLevels(local_map_, config_.ndt, config_.first_resolutions);
    return first_levels_;
}

// The verdict, the uncertainty and the degeneracy of the match; in a tunnel the pose keeps the
// constant-velocity prediction along the weak directions.
void Odometry::judge(OdometryStep& s) {
    const double m = s.registration.matched_fraction;
    matched_average_ = matched_average_ < 0.0 ? m : 0.5 * (matched_average_ + m);  // the last few steps
    s.uncertainty = uncertainty::paperUncertainty(s.registration, config_.paper);
    s.verdict = uncertainty::judgeMatch(s.registration, config_.verdict);
    if (s.points < std::size_t(config_.min_points)) {  // too few to tell a wrong match
        s.verdict.reliable = false;
        s.verdict.reasons.push_back("only " + std::to_string(s.points) + " points after preprocessing (needs " +
                                    std::to_string(config_.min_points) + ")");
    }
    const uncertainty::Degeneracy dg = uncertainty::degeneracy(s.plane_hessian, config_.degenerate);
    s.ratio_t = dg.ratio_t;
    s.ratio_r = dg.ratio_r;
    s.degenerate = s.degenerate || dg.degenerate;
    if (dg.degenerate && config_.remap_degenerate && steps_ >= 2)
        s.T_world_sensor = uncertainty::remapDegenerate(s.T_world_sensor, last_pose_ * velocity_, s.plane_hessian,
                                                        config_.degenerate);
}

// The relative motion (edge, next prediction) from the final pose, both kept in SO(3); the
// scan as a keyframe where it is one.
void Odometry::advance(OdometryStep& s, std::shared_ptr<const PointCloud> cloud) {
    s.T_world_sensor = orthonormalized(s.T_world_sensor);
    s.T_prev_curr = orthonormalized(last_pose_.inverse() * s.T_world_sensor);
    velocity_ = s.T_prev_curr;
    last_pose_ = s.T_world_sensor;
    ++steps_;
    if (config_.mode != Mode::Default) {
        addKeyframe(s.T_world_sensor, std::move(cloud));
        return;
    }
    const Eigen::Isometry3d d = last_keyframe_pose_.inverse() * s.T_world_sensor;
    const double angle = rad2deg(Eigen::AngleAxisd(d.linear()).angle());
    if (d.translation().norm() < config_.keyframe_distance && angle < config_.keyframe_angle_deg) return;
    s.keyframe = true;
    addKeyframe(s.T_world_sensor, std::move(cloud));
    last_keyframe_pose_ = s.T_world_sensor;
    const auto t0 = Clock::now();
    rebuildLocalMap();
    s.map_ms = msSince(t0);
}

OdometryStep Odometry::process(double t, const PointCloud& scan, const PreparedScan* prepared) {
    OdometryStep s;
    s.t = t;
    const auto t0 = Clock::now();
    PreparedScan own;
    if (!prepared) {
        own = prepare(scan);
        prepared = &own;
    }
    const double dt = steps_ > 0 ? t - last_t_ : 0.0;
    auto cloud = std::make_shared<const PointCloud>(undistort(scan, *prepared, dt, s));
    last_t_ = t;
    s.points = cloud->size();
    // Work done in prepare() counts as preprocessing wherever it ran.
    s.preprocess_ms = msSince(t0) + (prepared == &own ? 0.0 : prepared->ms);
    s.plane_hessian = prepared->plane_hessian;
    if (cloud->size() < std::size_t(std::max(10, config_.min_points))) s.degenerate = true;
    if (cloud->size() < 10) {
        if (steps_ == 0) throw Error("scan at t=" + std::to_string(t), "fewer than 10 points after preprocessing");
        // Nothing to match (a sensor dropout, a scan of sky): carry on with the prediction;
        // the scan is neither a keyframe nor a reference.
        s.skipped = true;
        s.verdict.reasons = {"fewer than 10 points: not matched, pose predicted"};
        s.T_prev_curr = velocity_;
        s.T_world_sensor = last_pose_ * velocity_;
        last_pose_ = s.T_world_sensor;
        ++steps_;
        return s;
    }
    if (steps_ == 0) {  // the first scan defines the world frame
        // The map is the scan without its vehicles; with them it is the map of the other way
        // of matching while slow (matchBothWaysWhenSlow).
        if (moving_only_.size() > cloud->size()) vehicle_cloud_ = std::move(moving_only_);
        moving_only_ = PointCloud{};
        s.keyframe = true;
        s.verdict.reliable = true;
        addKeyframe(Eigen::Isometry3d::Identity(), cloud);
        last_keyframe_pose_ = Eigen::Isometry3d::Identity();
        if (config_.mode == Mode::Default) rebuildLocalMap();
        ++steps_;
        return s;
    }
    const auto t1 = Clock::now();
    if (config_.mode == Mode::Paper)
        matchToPreviousScan(*cloud, s);
    else
        cloud = matchBothWaysWhenSlow(std::move(cloud), s);
    s.register_ms = msSince(t1);
    judge(s);
    advance(s, std::move(cloud));
    return s;
}

}  // namespace ndtslam::odometry
