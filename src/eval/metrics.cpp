// The paper's section 4 error analysis plus the metrics users cross-check with evo and KITTI.
#include "ndtslam/eval/metrics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::eval {

Alignment alignmentFromString(const std::string& s) {
    if (s == "initial") return Alignment::Initial;
    if (s == "se3") return Alignment::SE3;
    if (s == "none") return Alignment::None;
    throw Error("--align", "unknown alignment '" + s + "' (expected initial, se3, none)");
}

std::string toString(Alignment a) {
    switch (a) {
        case Alignment::Initial: return "initial";
        case Alignment::SE3: return "se3";
        case Alignment::None: return "none";
    }
    return "?";
}

Stats statsOf(const std::vector<double>& v) {
    Stats s;
    s.n = v.size();
    if (v.empty()) return s;
    double sum = 0.0, sq = 0.0;
    for (double x : v) {
        sum += x;
        sq += x * x;
        s.max = std::max(s.max, x);
    }
    s.mean = sum / double(v.size());
    s.rmse = std::sqrt(sq / double(v.size()));
    double var = 0.0;
    for (double x : v) var += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(var / double(v.size()));
    return s;
}

std::optional<Eigen::Isometry3d> interpolate(const io::Trajectory& tr, double t, double max_dt) {
    if (tr.empty() || t < tr.front().t || t > tr.back().t) return std::nullopt;
    const auto it = std::lower_bound(tr.begin(), tr.end(), t,
                                     [](const io::StampedPose& p, double x) { return p.t < x; });
    if (it->t == t) return it->T;
    const io::StampedPose& b = *it;
    const io::StampedPose& a = *(it - 1);
    if (t - a.t > max_dt || b.t - t > max_dt) return std::nullopt;
    const double s = (t - a.t) / (b.t - a.t);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = (1.0 - s) * a.T.translation() + s * b.T.translation();
    T.linear() = Eigen::Quaterniond(a.T.linear())
                     .slerp(s, Eigen::Quaterniond(b.T.linear()))
                     .toRotationMatrix();
    return T;
}

namespace {

// Heading (rad from east, counter-clockwise) of the track at i from its neighbours; nullopt
// when the track does not move horizontally there.
std::optional<double> trackHeading(const std::vector<Eigen::Vector3d>& p, std::size_t i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(p.size() - 1, i + 1);
    const Eigen::Vector2d d = (p[b] - p[a]).head<2>();
    if (d.norm() < 1e-3) return std::nullopt;
    return std::atan2(d.y(), d.x());
}

// Direction of travel over the first `dist` metres.
std::optional<double> initialHeading(const std::vector<Eigen::Vector3d>& p, double dist) {
    for (std::size_t i = 1; i < p.size(); ++i) {
        const Eigen::Vector2d d = (p[i] - p[0]).head<2>();
        if (d.norm() >= dist) return std::atan2(d.y(), d.x());
    }
    return std::nullopt;
}

}  // namespace

namespace {

// Poses of both at the common epochs (those of the reference, the other interpolated).
struct Associated {
    std::vector<double> times;
    std::vector<Eigen::Isometry3d> E, G;
};

Associated associate(const io::Trajectory& estimate, const io::Trajectory& gt, const EvalConfig& config) {
    if (estimate.empty() || gt.empty()) throw Error("eval", "empty trajectory");
    const double lo = std::max(estimate.front().t, gt.front().t);
    const double hi = std::min(estimate.back().t, gt.back().t);
    if (!(lo <= hi))
        throw Error("eval", "estimate (" + std::to_string(estimate.front().t) + " .. " +
                                std::to_string(estimate.back().t) + " s) and ground truth (" +
                                std::to_string(gt.front().t) + " .. " + std::to_string(gt.back().t) +
                                " s) do not overlap in time");
    Associated a;
    const bool at_gt = config.at == AssociateAt::GroundTruth;
    const io::Trajectory& ref = at_gt ? gt : estimate;
    const io::Trajectory& other = at_gt ? estimate : gt;
    for (const io::StampedPose& p : ref) {
        const auto q = interpolate(other, p.t, config.max_dt);
        if (!q) continue;
        a.times.push_back(p.t);
        (at_gt ? a.G : a.E).push_back(p.T);
        (at_gt ? a.E : a.G).push_back(*q);
    }
    if (a.times.size() < 2)
        throw Error("eval", "fewer than 2 epochs associate within --max-dt " + std::to_string(config.max_dt) + " s");
    return a;
}

// The estimate's frame in the ground truth's, as the alignment asks.
Eigen::Isometry3d alignment(const std::vector<Eigen::Vector3d>& pe, const std::vector<Eigen::Vector3d>& pg,
                            const Associated& a, const EvalConfig& config) {
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    if (config.alignment == Alignment::Initial && config.gt_attitude) {
        // The paper: the frames calibrated at the start, nothing fitted: the first pose.
        // (Aligning the heading only would leave the vehicle's initial roll and pitch out:
        // a 0.75 deg slope at the start becomes 1.3 % of the distance in altitude error.)
        A = a.G[0] * a.E[0].inverse();
    } else if (config.alignment == Alignment::Initial) {
        // Positions only (GNSS): first position and heading aligned. Headings are the
        // directions of travel over the first 2 m (frame-independent: GNSS has no attitude).
        const auto hg = initialHeading(pg, 2.0), he = initialHeading(pe, 2.0);
        const double yaw = hg && he ? *hg - *he : 0.0;
        A.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        A.translation() = pg[0] - A.linear() * pe[0];
    } else if (config.alignment == Alignment::SE3) {
        Eigen::Matrix3Xd src(3, pe.size()), dst(3, pg.size());
        for (std::size_t i = 0; i < pe.size(); ++i) {
            src.col(Eigen::Index(i)) = pe[i];
            dst.col(Eigen::Index(i)) = pg[i];
        }
        A.matrix() = Eigen::umeyama(src, dst, false);  // rigid (Umeyama 1991), as evo -a
    }
    return A;
}

// Per-epoch errors along the ground truth's heading, and their statistics (the paper's 2D and
// 3D are sums of the absolute components).
void epochErrors(const std::vector<double>& times, const std::vector<Eigen::Vector3d>& pe,
                 const std::vector<Eigen::Vector3d>& pg, EvalResult& r) {
    std::vector<double> lat, lon, alt, hor, e3, p2, p3;
    double heading = initialHeading(pg, 2.0).value_or(0.0);
    for (std::size_t i = 0; i < times.size(); ++i) {
        if (const auto h = trackHeading(pg, i)) heading = *h;  // stopped: keep the last heading
        EpochError e;
        e.t = times[i];
        e.p_est = pe[i];
        e.p_gt = pg[i];
        e.heading = heading;
        const Eigen::Vector3d d = pe[i] - pg[i];
        const Eigen::Vector2d fwd(std::cos(heading), std::sin(heading)), left(-fwd.y(), fwd.x());
        e.longitudinal = d.head<2>().dot(fwd);
        e.lateral = d.head<2>().dot(left);
        e.altitude = d.z();
        e.horizontal = d.head<2>().norm();
        e.error_3d = d.norm();
        r.epochs.push_back(e);
        lat.push_back(std::abs(e.lateral));
        lon.push_back(std::abs(e.longitudinal));
        alt.push_back(std::abs(e.altitude));
        hor.push_back(e.horizontal);
        e3.push_back(e.error_3d);
        p2.push_back(std::abs(e.lateral) + std::abs(e.longitudinal));
        p3.push_back(p2.back() + std::abs(e.altitude));
    }
    r.lateral = statsOf(lat);
    r.longitudinal = statsOf(lon);
    r.altitude = statsOf(alt);
    r.horizontal = statsOf(hor);
    r.error_3d = statsOf(e3);
    r.paper_2d = statsOf(p2);
    r.paper_3d = statsOf(p3);
}

// Relative pose errors between consecutive epochs, per epoch and as RMSE.
void relativeErrors(const std::vector<Eigen::Isometry3d>& E, const std::vector<Eigen::Isometry3d>& G,
                    EvalResult& r) {
    double st = 0.0, sr = 0.0;
    for (std::size_t i = 0; i + 1 < E.size(); ++i) {
        const Eigen::Isometry3d err = (G[i].inverse() * G[i + 1]).inverse() * (E[i].inverse() * E[i + 1]);
        st += err.translation().squaredNorm();
        const double a = rotationError(err, Eigen::Isometry3d::Identity());
        sr += a * a;
        r.epochs[i + 1].rpe_trans = err.translation().norm();
        r.epochs[i + 1].rpe_rot = a;
    }
    const double n = double(E.size() - 1);
    r.rpe_trans_rmse_m = std::sqrt(st / n);
    r.rpe_rot_rmse_deg = rad2deg(std::sqrt(sr / n));
}

}  // namespace

EvalResult evaluate(const io::Trajectory& estimate, const io::Trajectory& gt, const EvalConfig& config) {
    Associated a = associate(estimate, gt, config);
    std::vector<Eigen::Vector3d> pe(a.times.size()), pg(a.times.size());
    for (std::size_t i = 0; i < a.times.size(); ++i) {
        pe[i] = a.E[i].translation();
        pg[i] = a.G[i].translation();
    }
    EvalResult r;
    r.T_gt_est = alignment(pe, pg, a, config);
    for (auto& p : pe) p = r.T_gt_est * p;
    for (auto& T : a.E) T = r.T_gt_est * T;
    epochErrors(a.times, pe, pg, r);
    r.duration_s = a.times.back() - a.times.front();
    // The paper's "gradient" is the mean error divided by the duration (Table 2: 6.64 / 395).
    if (r.duration_s > 0.0) {
        r.gradient_2d = r.horizontal.mean / r.duration_s;
        r.gradient_3d = r.error_3d.mean / r.duration_s;
        r.paper_gradient_2d = r.paper_2d.mean / r.duration_s;
        r.paper_gradient_3d = r.paper_3d.mean / r.duration_s;
    }
    r.ate_rmse_m = r.error_3d.rmse;
    relativeErrors(a.E, a.G, r);
    if (const auto k = kittiMetric(a.G, a.E)) {
        r.kitti_t_err_pct = k->t_err_pct;
        r.kitti_r_err_deg_per_100m = k->r_err_deg_per_100m;
    }
    return r;
}

ReliabilityStats reliabilityStats(const std::vector<EpochError>& epochs,
                                  const std::vector<double>& times,
                                  const std::vector<double>& radius, double max_dt) {
    ReliabilityStats r;
    std::vector<double> used;
    double over = 0.0, under = 0.0;
    std::size_t n_over = 0, n_under = 0;
    for (const EpochError& e : epochs) {
        const auto it = std::lower_bound(times.begin(), times.end(), e.t);
        std::size_t best = times.size();
        double best_dt = max_dt;
        for (auto j : {it - times.begin() - 1, it - times.begin()}) {
            if (j < 0 || std::size_t(j) >= times.size()) continue;
            const double dt = std::abs(times[std::size_t(j)] - e.t);
            if (dt <= best_dt) best = std::size_t(j), best_dt = dt;
        }
        if (best == times.size()) continue;
        const double rad = radius[best];
        if (!(rad > 0.0)) continue;  // no bound at this epoch (the first, the gauge): not borrowed from a neighbour
        used.push_back(rad);
        if (rad >= e.error_3d) over += rad - e.error_3d, ++n_over;
        else under += e.error_3d - rad, ++n_under;
    }
    r.epochs = used.size();
    if (used.empty()) return r;
    r.coverage = double(n_over) / double(used.size());
    r.mean_over_m = n_over ? over / double(n_over) : 0.0;
    r.mean_under_m = n_under ? under / double(n_under) : 0.0;
    r.radius = statsOf(used);
    return r;
}

std::optional<KittiMetric> kittiMetric(const std::vector<Eigen::Isometry3d>& gt,
                                       const std::vector<Eigen::Isometry3d>& est) {
    if (gt.size() != est.size() || gt.size() < 2) return std::nullopt;
    std::vector<double> dist(gt.size(), 0.0);
    for (std::size_t i = 1; i < gt.size(); ++i)
        dist[i] = dist[i - 1] + (gt[i].translation() - gt[i - 1].translation()).norm();
    const double lengths[] = {100, 200, 300, 400, 500, 600, 700, 800};
    double t_sum = 0.0, r_sum = 0.0;
    std::size_t n = 0;
    for (std::size_t first = 0; first < gt.size(); first += 10) {  // devkit: step_size 10
        for (double len : lengths) {
            std::size_t last = first;
            while (last < gt.size() && dist[last] <= dist[first] + len) ++last;
            if (last >= gt.size()) continue;
            const Eigen::Isometry3d dg = gt[first].inverse() * gt[last];
            const Eigen::Isometry3d de = est[first].inverse() * est[last];
            const Eigen::Isometry3d err = de.inverse() * dg;
            t_sum += err.translation().norm() / len;
            r_sum += rotationError(err, Eigen::Isometry3d::Identity()) / len;
            ++n;
        }
    }
    if (n == 0) return std::nullopt;
    KittiMetric k;
    k.segments = n;
    k.t_err_pct = 100.0 * t_sum / double(n);
    k.r_err_deg_per_100m = 100.0 * rad2deg(r_sum / double(n));
    return k;
}

}  // namespace ndtslam::eval
