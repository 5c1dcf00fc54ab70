// The pipeline, one scan at a time: odometry, the pose graph and loop closure, then the result.
#include "ndtslam/pipeline/pipeline.hpp"

#include <algorithm>
#include <filesystem>

#include "ndtslam/core/error.hpp"
#include "ndtslam/urban/moving_filter.hpp"
#include "map_points.hpp"

namespace ndtslam::pipeline {

namespace {

// Vehicles around the ego in this scan, moving or parked against the previous scan's.
class TrafficCounter {
  public:
    explicit TrafficCounter(const urban::TrafficConfig& c) : config_(c) {}
    TrafficRow count(const PointCloud& scan, const odometry::OdometryStep& s, bool first) {
        std::vector<urban::Vehicle> v = urban::detectVehicles(scan, config_);
        if (!first) urban::markMoving(v, previous_, s.T_prev_curr, s.t - previous_t_, config_);
        TrafficRow row;
        row.t = s.t;
        row.vehicles = int(v.size());
        for (const auto& x : v) row.moving += x.moving ? 1 : 0;
        row.traffic_class = urban::trafficClass(double(v.size()), config_);
        previous_ = std::move(v);
        previous_t_ = s.t;
        return row;
    }

  private:
    urban::TrafficConfig config_;
    std::vector<urban::Vehicle> previous_;
    double previous_t_ = 0.0;
};

void addToStats(Stats& st, const odometry::OdometryStep& s) {
    st.preprocess_ms += s.preprocess_ms;
    st.register_ms += s.register_ms;
    st.map_ms += s.map_ms;
    st.moving_points_removed += double(s.moving_removed);
    st.ground_scans += s.ground_matches > 0 ? 1 : 0;
    st.keyframes += s.keyframe ? 1 : 0;
    st.degenerate_scans += s.degenerate ? 1 : 0;
    st.skipped_scans += s.skipped ? 1 : 0;
    st.unreliable_matches += s.verdict.reliable ? 0 : 1;
}

// The scan's road points moved into the frame its pose refers to, as the odometry deskews the
// scan, with the step's own motion.
PointCloud deskewedRoad(const PointCloud& road, const odometry::OdometryStep& s, double dt,
                        const odometry::OdometryConfig& c) {
    if (!s.deskewed) return road;
    if (c.deskew_times && road.hasTime() && dt > 0.0) return odometry::deskewByTimes(road, s.T_prev_curr, dt);
    return c.deskew_azimuth != 0 ? odometry::deskew(road, s.T_prev_curr, c.deskew_azimuth) : road;
}

// Successive keyframes' road, pair by pair: the lasers' elevation error (see Result).
class ElevationErrorTracker {
  public:
    void add(PointCloud road, const Eigen::Isometry3d& T_world_sensor) {
        if (road.empty()) return;
        if (!previous_.empty())
            if (const auto e = odometry::elevationErrorFromPair(previous_, previous_pose_, road, T_world_sensor))
                samples_.push_back(*e);
        previous_ = std::move(road);
        previous_pose_ = T_world_sensor;
    }
    odometry::ElevationError summary() const { return odometry::summarizeElevationError(samples_); }

  private:
    PointCloud previous_;
    Eigen::Isometry3d previous_pose_ = Eigen::Isometry3d::Identity();
    std::vector<double> samples_;
};

Eigen::Isometry3d outputWorld(WorldFrame frame, bool enu,
                              const std::optional<Eigen::Vector3d>& first_road) {
    Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
    if (frame != WorldFrame::Level || enu) return world;
    if (!first_road) throw Error("--world-frame", "level: no road found in the first scan");
    world.linear() = odometry::levelRotation(*first_road);
    return world;
}

io::ReliabilityRow reliabilityRow(const odometry::OdometryStep& s, const graph::Slam& slam,
                                  std::size_t k) {
    io::ReliabilityRow row;
    const auto& u = s.uncertainty;
    row.t = s.t;
    row.U_delta = u.U_delta;
    row.U_t = u.U_t;
    row.U_N = u.U_N;
    row.U = u.U;
    row.reliability_m = u.reliability_m;
    row.radius95_m = slam.radius95()[k];
    row.iterations = s.registration.iterations;
    row.converged = k == 0 || s.registration.converged;
    row.nvtl = s.registration.nvtl;
    row.matched_fraction = s.registration.matched_fraction;
    row.points = double(s.points);
    row.degenerate = s.skipped ? 2 : s.degenerate ? 1 : 0;
    row.ratio_t = s.ratio_t;
    row.ratio_r = s.ratio_r;
    row.distance_m = slam.distance()[k];
    row.moving_objects = s.moving_objects;
    row.moving_mean = slam.movingMean()[k];
    row.reliable = s.verdict.reliable;
    row.inlier_fraction = s.registration.inlier_fraction;
    row.median_residual_m = s.registration.median_residual_m;
    row.keyframe = s.keyframe;
    return row;
}

// After the graph: poses in the output world, reliability rows, loops, the height check.
void collect(const graph::Slam& slam, Result& r) {
    const bool enu = slam.priorsUsed() > 0;
    r.world = outputWorld(r.options.world_frame, enu, r.roads.front());
    r.world_frame = enu                                          ? "enu"
                    : r.options.world_frame == WorldFrame::Level ? "level"
                                                                 : "first scan";
    r.priors_used = slam.priorsUsed();
    r.prior_note = slam.priorNote();
    for (std::size_t k = 0; k < r.steps.size(); ++k) {
        r.odometry.push_back(r.world * slam.T_world_odom() * r.steps[k].T_world_sensor);
        r.optimized.push_back(r.world * slam.optimized()[k]);
        r.reliability.push_back(reliabilityRow(r.steps[k], slam, k));
    }
    r.loops = slam.loops();
    for (const auto& l : r.loops) {
        r.loop_from_t.push_back(slam.graph().time(l.from));
        r.loop_to_t.push_back(slam.graph().time(l.to));
        r.stats.loops_accepted += l.accepted ? 1 : 0;
    }
    r.vertical = odometry::verticalConsistency(slam.optimized(), r.roads);
    r.stats.graph_ms = slam.graph_ms;
    r.stats.loops_ms = slam.loop_ms;
}

}  // namespace

WorldFrame worldFrameFromString(const std::string& s) {
    if (s == "first-scan") return WorldFrame::FirstScan;
    if (s == "level") return WorldFrame::Level;
    throw Error("--world-frame", "expected first-scan or level, got '" + s + "'");
}

namespace {
std::string defaultArchiveFolder() {
    std::error_code ec;
    const std::filesystem::path tmp = std::filesystem::temp_directory_path(ec);
    return ec ? std::string("/tmp") : tmp.string();
}
}  // namespace

struct Pipeline::Impl {
    Impl(Options options, Hooks h) : hooks(std::move(h)), traffic(options.traffic_config) {
        r.options = std::move(options);
    }
    Result r;
    Hooks hooks;
    std::shared_ptr<graph::Slam> slam;  // made at the first scan, once the sensor is chosen
    TrafficCounter traffic;
    ElevationErrorTracker elevation;
    bool finished = false;

    // The first scan: the sensor preset, then the graph with its archive, priors and filter.
    void start(const PointCloud& first_scan, bool kitti_layout) {
        const Options& o = r.options;
        odometry::OdometryConfig& odo = r.options.slam.odometry;
        r.sensor = chooseSensor(o.sensor, first_scan, kitti_layout, o.user, odo);
        if (!r.sensor.warning.empty() && hooks.warning) hooks.warning(r.sensor.warning);
        slam = std::make_shared<graph::Slam>(r.options.slam);
        // Old keyframe scans go to an anonymous file, so memory does not grow with the drive.
        slam->setArchiveFolder(o.archive_folder.empty() ? defaultArchiveFolder()
                                                        : o.archive_folder);
        for (const PositionPrior& p : o.priors)
            slam->addPositionPrior(p.t, p.position, p.covariance);
        if (odo.remove_moving) slam->setPointFilter(urban::odometryMovingFilter(odo.voxel));
    }
};

Pipeline::Pipeline(Options options, Hooks hooks)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(hooks))) {}

Pipeline::~Pipeline() = default;

bool Pipeline::started() const { return impl_->slam != nullptr; }

void Pipeline::addPositionPrior(const PositionPrior& p) {
    if (impl_->finished) throw Error("pipeline", "addPositionPrior() after finish()");
    if (impl_->slam) impl_->slam->addPositionPrior(p.t, p.position, p.covariance);
    else impl_->r.options.priors.push_back(p);  // added to the graph with the first scan
}

std::vector<PositionPrior> priorsFromFixes(const std::vector<io::GnssFix>& fixes, const graph::GnssConfig& g,
                                           const std::optional<io::Geodetic>& origin, io::Geodetic* used) {
    const io::Trajectory enu = io::gnssToEnu(fixes, origin, used);
    std::vector<PositionPrior> priors;
    for (std::size_t k = 0; k < fixes.size(); ++k) {
        const io::GnssFix& f = fixes[k];
        Eigen::Vector3d sd(g.sigma_horizontal, g.sigma_horizontal, g.sigma_vertical);
        if (f.sd_e && f.sd_n && f.sd_u) sd = Eigen::Vector3d(*f.sd_e, *f.sd_n, *f.sd_u);
        priors.push_back({enu[k].t, enu[k].T.translation(), sd.cwiseProduct(sd).asDiagonal()});
    }
    return priors;
}

PointCloud Pipeline::localMap() const {
    return impl_->slam ? impl_->slam->odometry().localMap() : PointCloud{};
}

PreparedScan Pipeline::prepare(const PointCloud& scan) const {
    if (!impl_->slam) throw Error("pipeline", "prepare() needs the first scan added");
    PreparedScan p;
    p.scan = impl_->slam->odometry().prepare(scan);
    p.road = odometry::roadNormal(scan);
    return p;
}

const odometry::OdometryStep& Pipeline::add(double t, const PointCloud& scan,
                                            const PreparedScan* prepared, bool kitti_layout) {
    Impl& m = *impl_;
    if (m.finished) throw Error("pipeline", "add() after finish()");
    if (!m.slam) m.start(scan, kitti_layout);
    PreparedScan own;
    if (!prepared) {
        own = prepare(scan);
        prepared = &own;
    }
    odometry::OdometryStep s = m.slam->process(t, scan, &prepared->scan);
    Result& r = m.r;
    addToStats(r.stats, s);
    if (r.options.traffic) {
        r.traffic.push_back(m.traffic.count(scan, s, r.steps.empty()));
        r.stats.vehicles += double(r.traffic.back().vehicles);
    }
    r.roads.push_back(prepared->road);
    if (s.keyframe) {  // the road of keyframes only: a few metres apart, a tenth of the scans
        const odometry::OdometryConfig& odo = r.options.slam.odometry;
        PointCloud road = odometry::roadPoints(scan, odometry::elevationRoadConfig());
        odometry::raiseElevations(road, odo.vertical_correction_deg);  // as the odometry's scans
        const double dt = r.steps.empty() ? 0.0 : t - r.steps.back().t;
        m.elevation.add(deskewedRoad(road, s, dt, odo), s.T_world_sensor);
    }
    s.registration.hessian.setZero();  // not needed past this point
    s.plane_hessian.setZero();
    r.steps.push_back(s);
    return r.steps.back();
}

Result Pipeline::finish() {
    Impl& m = *impl_;
    if (m.finished) throw Error("pipeline", "finish() called twice");
    if (!m.slam) throw Error("pipeline", "no scans were added");
    m.finished = true;
    m.slam->finish();
    Result& r = m.r;
    r.stats.scans = r.steps.size();
    collect(*m.slam, r);
    r.elevation_error = m.elevation.summary();
    if (!r.prior_note.empty() && m.hooks.warning) m.hooks.warning(r.prior_note);
    if (r.stats.unreliable_matches > 0 && m.hooks.warning)
        m.hooks.warning(std::to_string(r.stats.unreliable_matches) + " of " +
                        std::to_string(r.steps.size()) +
                        " matches are not reliable (reliability.csv, column reliable)");
    r.slam = std::move(m.slam);
    return std::move(r);
}

std::vector<Pipeline::TimedPose> Pipeline::keyframes() const {
    std::vector<TimedPose> kfs;
    if (!impl_->slam) return kfs;
    const graph::PoseGraph& g = impl_->slam->graph();
    kfs.reserve(g.numNodes());
    for (std::size_t k = 0; k < g.numNodes(); ++k) kfs.push_back({g.time(int(k)), g.pose(int(k))});
    return kfs;
}

std::vector<Pipeline::TimedPose> Pipeline::trajectory() const {
    std::vector<TimedPose> poses;
    if (!impl_->slam) return poses;
    const std::vector<Eigen::Isometry3d> T = impl_->slam->livePoses();
    const std::vector<double>& t = impl_->slam->scanTimes();
    for (std::size_t i = 0; i < T.size(); ++i) poses.push_back({t[i], T[i]});
    return poses;
}

std::size_t Pipeline::loopsVerified() const {
    if (!impl_->slam) return 0;
    const auto& loops = impl_->slam->loops();
    return std::size_t(std::count_if(loops.begin(), loops.end(), [](const graph::LoopRecord& l) { return l.verified; }));
}

Eigen::Isometry3d Pipeline::mapFromOdometry() const {
    return impl_->slam ? impl_->slam->liveCorrection() : Eigen::Isometry3d::Identity();
}

double Pipeline::radius95() const { return impl_->slam ? impl_->slam->liveRadius95() : 0.0; }

PointCloud Pipeline::map(double voxel) const {
    if (!impl_->slam) return {};
    return keyframeMap(*impl_->slam, Eigen::Isometry3d::Identity(), voxel);
}

}  // namespace ndtslam::pipeline
