// The seed paper's graph SLAM (section 3): NDT odometry edges (eq 8-10 information), loop
// closures verified by NDT, pose graph on Ceres (eq 11-12).
#include "ndtslam/graph/slam.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/uncertainty/degeneracy.hpp"

namespace ndtslam::graph {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

EdgeModel edgeModelFromString(const std::string& s) {
    if (s == "paper") return EdgeModel::Paper;
    if (s == "hessian") return EdgeModel::Hessian;
    if (s == "fixed") return EdgeModel::Fixed;
    if (s == "geometry") return EdgeModel::Geometry;
    throw Error("--edge-model", "unknown model '" + s + "' (expected paper, hessian, fixed or geometry)");
}
std::string toString(EdgeModel m) {
    switch (m) {
        case EdgeModel::Paper: return "paper";
        case EdgeModel::Hessian: return "hessian";
        case EdgeModel::Fixed: return "fixed";
        case EdgeModel::Geometry: return "geometry";
    }
    return "?";
}

LoopCheck verifyLoop(const PointCloud& source, const PointCloud& target,
                     const Eigen::Isometry3d& guess, const LoopConfig& config,
                     const ndt::NdtConfig& ndt) {
    LoopCheck best;
    double best_res = 1e300;
    for (double yaw : config.yaw_guesses_deg) {
        const Eigen::Isometry3d g = guess * poseFromXYZRPY(0, 0, 0, 0, 0, deg2rad(yaw));
        ndt::NdtConfig c = ndt;
        c.compute_residual = true;
        const ndt::RegistrationResult r = ndt::alignMultiResolution(source, target, g, c, config.resolutions);
        if (r.mean_residual_m < best_res) {
            best_res = r.mean_residual_m;
            best.registration = r;
        }
    }
    best.ok = best.registration.converged && best.registration.mean_residual_m <= config.max_residual &&
              best.registration.matched_fraction >= config.min_matched;
    return best;
}

SlamConfig SlamConfig::paperMode() {
    SlamConfig c;
    c.odometry = odometry::OdometryConfig::paperMode();
    c.loop.enabled = false;  // the paper's graph holds consecutive NDT edges only
    c.radius95_scale = 1.0;
    c.radius95_per_m = 0.0;
    c.radius95_floor_m = 0.05;
    c.radius95_moving_gain = 0.0;
    return c;
}

SlamConfig SlamConfig::forMode(odometry::Mode m) { return m == odometry::Mode::Paper ? paperMode() : SlamConfig{}; }

Slam::Slam(const SlamConfig& config) : config_(config), odo_(config.odometry) {}
Slam::~Slam() = default;

odometry::OdometryStep Slam::process(double t, const PointCloud& scan, const odometry::PreparedScan* prepared) {
    odometry::OdometryStep s = odo_.process(t, scan, prepared);
    if (!odom_.empty()) odom_distance_ += (s.T_world_sensor.translation() - odom_.back().translation()).norm();
    odom_.push_back(s.T_world_sensor);
    scan_t_.push_back(t);
    if (odom_.size() > 1 && !s.skipped) moving_sum_ += s.moving_objects, ++moving_matched_;
    moving_mean_.push_back(moving_matched_ ? moving_sum_ / double(moving_matched_) : 0.0);
    if (s.keyframe) {
        const auto t0 = std::chrono::steady_clock::now();
        const int k = graph_.addNode(t, s.T_world_sensor);
        const double travel = kf_travel_.empty() ? 0.0
            : kf_travel_.back() + (s.T_world_sensor.translation() - odom_[kf_scan_.back()].translation()).norm();
        if (k > 0) {
            const Eigen::Isometry3d& prev = odom_[kf_scan_.back()];
            Edge e;
            e.i = k - 1;
            e.j = k;
            e.T_i_j = prev.inverse() * s.T_world_sensor;
            if (config_.edge_model == EdgeModel::Paper) {
                // eq 8-10 of this scan's match (scan-to-map: the keyframe's match stands for
                // the whole edge).
                e.information = s.uncertainty.information;
            } else if (config_.edge_model == EdgeModel::Hessian) {
                // The NDT Hessian is over the pose perturbation (t + dt, exp(w) R) in the target
                // frame: scan-to-scan the edge's own frame; scan-to-map the world frame, which the
                // edge residual of keyframe a -> b sees rotated by R_a' (both blocks).
                const Eigen::Matrix3d R = config_.odometry.mode == odometry::Mode::Paper
                                              ? Eigen::Matrix3d(Eigen::Matrix3d::Identity())
                                              : Eigen::Matrix3d(prev.linear());
                e.information = uncertainty::hessianInformation(s.registration.hessian, config_.hessian_scale, R);
            } else if (config_.edge_model == EdgeModel::Geometry) {
                // The plane Hessian is in the current scan's frame, the edge in the previous keyframe's.
                e.information = uncertainty::geometryInformation(s.plane_hessian, s.uncertainty.U,
                                                                 config_.odometry.paper.C_p, e.T_i_j.linear().transpose());
                if (e.information.isZero(0.0)) e.information = s.uncertainty.information;
            } else {
                e.information.setZero();
                e.information.topLeftCorner<3, 3>() =
                    Eigen::Matrix3d::Identity() / (config_.fixed_sigma_t * config_.fixed_sigma_t);
                const double sr = deg2rad(config_.fixed_sigma_r_deg);
                e.information.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / (sr * sr);
            }
            // The paper's and the fixed model are isotropic: where the match left a direction
            // weak (a tunnel, an open field), the edge must be as weak along it. (The Hessian
            // model is weak there by construction.)
            if (s.degenerate && config_.edge_model != EdgeModel::Hessian && config_.edge_model != EdgeModel::Geometry) {
                // The plane Hessian is in the current scan's frame, the edge in the previous keyframe's.
                const Eigen::Matrix3d R_cur_edge = e.T_i_j.linear().transpose();
                e.information = uncertainty::inflateDegenerate(e.information, s.plane_hessian, R_cur_edge,
                                                               config_.odometry.degenerate);
            }
            graph_.addEdge(e);
        }
        kf_scan_.push_back(odom_.size() - 1);
        kf_travel_.push_back(travel);
        graph_ms += msSince(t0);
        if (config_.loop.enabled && k > 0) {
            const auto t1 = std::chrono::steady_clock::now();
            tryLoop(k);
            loop_ms += msSince(t1);
        }
        // Incremental: keeps loop candidates searched on optimised positions. Without loops
        // an odometry chain is already at its optimum, so this only costs after a loop. A solve
        // costs in proportion to the graph, so the interval grows with it (at least
        // optimize_every, at most a twentieth of the keyframes): the total cost stays linear in
        // the length of the drive instead of quadratic.
        const int interval = std::max(config_.optimize_every, k / 20);
        if (config_.optimize_every > 0 && loops_pending_ && k - last_optimized_ >= interval) {
            const auto t2 = std::chrono::steady_clock::now();
            graph_.optimize(10);
            graph_ms += msSince(t2);
            last_optimized_ = k;
            loops_pending_ = false;
        }
    }
    scan_kf_.push_back(int(kf_scan_.size()) - 1);
    return s;
}

Eigen::Isometry3d Slam::correction(int k) const {
    return graph_.pose(k) * odom_[kf_scan_[std::size_t(k)]].inverse();
}

Eigen::Isometry3d Slam::liveCorrection() const {
    return kf_scan_.empty() ? Eigen::Isometry3d::Identity() : correction(int(kf_scan_.size()) - 1);
}

double Slam::liveRadius95() const {
    if (!(config_.radius95_per_m > 0.0) || odom_.empty()) return 0.0;
    return config_.radius95_floor_m +
           config_.radius95_per_m * odom_distance_ * std::exp(config_.radius95_moving_gain * moving_mean_.back());
}

std::vector<Eigen::Isometry3d> Slam::livePoses() const {
    // Non-keyframes ride on their keyframe: same odometry offset, optimised keyframe pose.
    // (odom_ stays in the odometry frame: only the offset is taken from it.)
    std::vector<Eigen::Isometry3d> poses(odom_.size());
    for (std::size_t i = 0; i < odom_.size(); ++i) poses[i] = correction(scan_kf_[i]) * odom_[i];
    return poses;
}

void Slam::tryLoop(int k) {
    // Spacing first: it is cheaper than the candidate search below and rules out most keyframes.
    if (kf_travel_[std::size_t(k)] - last_loop_attempt_ < config_.loop.attempt_spacing) return;
    const Eigen::Isometry3d& Tk = graph_.pose(k);
    int best = -1;
    double best_d = config_.loop.max_distance;
    for (int j = 0; j < k; ++j) {
        if (kf_travel_[std::size_t(k)] - kf_travel_[std::size_t(j)] < config_.loop.min_travel) break;
        const double d = (graph_.pose(j).translation() - Tk.translation()).norm();
        if (d <= best_d && odo_.hasKeyframeCloud(std::size_t(j))) best_d = d, best = j;
    }
    if (best < 0) return;
    last_loop_attempt_ = kf_travel_[std::size_t(k)];
    // Target: the candidate keyframe and its neighbours, in the candidate's frame.
    PointCloud target;
    const Eigen::Isometry3d Tj_inv = graph_.pose(best).inverse();
    for (int n = std::max(0, best - config_.loop.target_neighbors);
         n <= std::min(k - 1, best + config_.loop.target_neighbors); ++n) {
        const PointCloud w = transformed(odo_.keyframeCloud(std::size_t(n)), Tj_inv * graph_.pose(n));
        target.points.insert(target.points.end(), w.points.begin(), w.points.end());
    }
    target = voxelDownsample(target, config_.odometry.map_voxel);
    LoopConfig lc = config_.loop;
    if (odo_.matchedAverage() > 0.0) lc.min_matched *= odo_.matchedAverage();
    const LoopCheck c = verifyLoop(odo_.keyframeCloud(std::size_t(k)), target, Tj_inv * Tk, lc, config_.odometry.ndt);
    LoopRecord rec;
    rec.from = k;
    rec.to = best;
    rec.verified = c.ok;
    rec.residual_m = c.registration.mean_residual_m;
    rec.matched = c.registration.matched_fraction;
    if (c.ok) {
        Edge e;
        e.i = best;
        e.j = k;
        e.T_i_j = c.registration.T_target_source;
        e.information = uncertainty::paperUncertainty(c.registration, config_.odometry.paper).information;
        e.robust = true;
        graph_.addEdge(e);
        loops_pending_ = true;  // solved at the next incremental optimisation; accepted or not
        rec.accepted = true;    // is settled there and finally in finish()
    }
    loops_.push_back(rec);
}

void Slam::addPositionPrior(double t, const Eigen::Vector3d& position, const Eigen::Matrix3d& covariance) {
    if (!std::isfinite(t) || !position.allFinite() || !covariance.allFinite())
        throw Error("GNSS fix at t=" + std::to_string(t), "has NaN");
    fixes_.push_back({t, position, covariance});
}

void Slam::applyPriors() {
    if (fixes_.empty() || scan_t_.empty()) return;
    // Each fix at time t: the odometry pose at t (interpolated between the two scans around
    // it), expressed as a lever on that scan's keyframe.
    struct Use {
        int node;
        Eigen::Vector3d lever, odo, enu;
        Eigen::Matrix3d cov;
    };
    std::vector<Use> uses;
    for (const Fix& f : fixes_) {
        const auto it = std::lower_bound(scan_t_.begin(), scan_t_.end(), f.t);
        std::size_t hi = std::size_t(it - scan_t_.begin());
        if (hi == scan_t_.size()) {
            if (f.t - scan_t_.back() > 1e-6) continue;
            hi = scan_t_.size() - 1;
        }
        const std::size_t lo = hi > 0 && scan_t_[hi] > f.t ? hi - 1 : hi;
        if (scan_t_[hi] < f.t - 1e-6 || scan_t_[lo] > f.t + 1e-6) continue;  // outside the drive
        if (std::min(f.t - scan_t_[lo], scan_t_[hi] - f.t) > config_.gnss.max_gap) continue;
        const double a = hi == lo ? 0.0 : (f.t - scan_t_[lo]) / (scan_t_[hi] - scan_t_[lo]);
        const Eigen::Vector3d p_odo = (1.0 - a) * odom_[lo].translation() + a * odom_[hi].translation();
        const std::size_t near = a < 0.5 ? lo : hi;
        const int k = scan_kf_[near];
        const Eigen::Isometry3d& Tk_odo = odom_[kf_scan_[std::size_t(k)]];
        Use u;
        u.node = k;
        u.lever = Tk_odo.inverse() * p_odo;
        u.odo = graph_.pose(k) * u.lever;  // where the graph has that point now
        u.enu = f.p;
        u.cov = f.cov;
        uses.push_back(u);
    }
    if (uses.size() < 2) {
        prior_note_ = "fewer than 2 GNSS fixes within the drive: priors not used";
        return;
    }
    // Yaw + translation (4 DoF) from the horizontal positions.
    Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
    for (const Use& u : uses) ca += u.odo / double(uses.size()), cb += u.enu / double(uses.size());
    double sxx = 0, sxy = 0, spread = 0;
    for (const Use& u : uses) {
        const Eigen::Vector3d a = u.odo - ca, b = u.enu - cb;
        sxx += a.x() * b.x() + a.y() * b.y();
        sxy += a.x() * b.y() - a.y() * b.x();
        spread = std::max(spread, b.head<2>().norm());
    }
    if (2.0 * spread < config_.gnss.min_spread) {
        prior_note_ = "GNSS fixes span less than " + std::to_string(config_.gnss.min_spread) +
                      " m: heading unknown, priors not used";
        return;
    }
    const double yaw = std::atan2(sxy, sxx);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = cb - T.linear() * ca;
    graph_.transformAll(T);
    T_world_odom_ = T;
    for (const Use& u : uses) {
        PositionPrior p;
        p.node = u.node;
        p.lever = u.lever;
        p.position = u.enu;
        p.information = u.cov.inverse();
        graph_.addPositionPrior(p);
    }
    UpPrior up;
    up.node = 0;
    up.up_in_node = graph_.pose(0).linear().transpose() * Eigen::Vector3d::UnitZ();
    up.sigma_rad = deg2rad(config_.gnss.up_sigma_deg);
    graph_.addUpPrior(up);
    priors_used_ = uses.size();
}

void Slam::finish() {
    const auto t0 = std::chrono::steady_clock::now();
    applyPriors();
    graph_.optimize(100);
    for (LoopRecord& l : loops_) {
        if (!l.verified) continue;
        for (std::size_t e = 0; e < graph_.edges().size(); ++e)
            if (graph_.edges()[e].robust && graph_.edges()[e].i == l.to && graph_.edges()[e].j == l.from)
                l.accepted = graph_.edgeActive(e);
    }
    // The drift model replaces the graph's radius: no marginal covariances needed then.
    const bool drift = config_.radius95_per_m > 0.0;
    const std::vector<Matrix6d> cov = drift ? std::vector<Matrix6d>{} : graph_.marginalCovariances();
    optimized_ = livePoses();
    radius95_.assign(odom_.size(), 0.0);
    if (!cov.empty())
        for (std::size_t i = 0; i < odom_.size(); ++i)
            radius95_[i] = config_.radius95_scale * graph::radius95(cov[std::size_t(scan_kf_[i])].topLeftCorner<3, 3>());
    distance_.assign(odom_.size(), 0.0);
    for (std::size_t i = 1; i < odom_.size(); ++i)
        distance_[i] = distance_[i - 1] + (optimized_[i].translation() - optimized_[i - 1].translation()).norm();
    if (drift)
        for (std::size_t i = 0; i < odom_.size(); ++i)
            radius95_[i] = config_.radius95_floor_m + config_.radius95_per_m * distance_[i] *
                                                          std::exp(config_.radius95_moving_gain * moving_mean_[i]);
    graph_ms += msSince(t0);
}

}  // namespace ndtslam::graph
