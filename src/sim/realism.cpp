#include "ndtslam/sim/realism.hpp"

#include <cmath>
#include <filesystem>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/city.hpp"
#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/uncertainty/degeneracy.hpp"

namespace ndtslam::sim {

namespace fs = std::filesystem;

namespace {

void addShape(const PointCloud& raw, const RealismConfig& c, SequenceStats& s) {
    const eval::ScanShape shape = eval::scanShape(raw, c.shape);
    s.points.push_back(double(shape.points));
    s.ground_share.push_back(shape.ground_share);
    s.linear.push_back(shape.linear);
    s.planar.push_back(shape.planar);
    s.scattered.push_back(shape.scattered);
    if (s.range_share.empty()) s.range_share.resize(shape.range_share.size());
    for (std::size_t b = 0; b < shape.range_share.size(); ++b)
        s.range_share[b].push_back(shape.range_share[b]);
    const uncertainty::Degeneracy d = uncertainty::degeneracy(uncertainty::planeHessian(raw), {});
    s.ratio_t.push_back(d.ratio_t);
    s.ratio_r.push_back(d.ratio_r);
}

// The step's true motion and the paper's scan-to-scan NDT error of `cur` onto `prev`, from zero
// motion and from the previous true step; the previous scan's NDT map is built once for both.
void addStepErrors(const PointCloud& cur, const PointCloud& prev, const Eigen::Isometry3d& truth,
                   const std::optional<Eigen::Isometry3d>& prev_step,
                   const odometry::OdometryConfig& paper, SequenceStats& s) {
    const ndt::Levels levels = ndt::makeLevels(prev, paper.ndt, paper.resolutions);
    // Returns a copy: the alignment's result is a temporary.
    auto estimate = [&](const Eigen::Isometry3d& guess) -> Eigen::Vector3d {
        return ndt::alignLevels(levels, cur, guess).T_target_source.translation();
    };
    const Eigen::Vector3d from_zero = estimate(Eigen::Isometry3d::Identity());
    s.step_length.push_back(truth.translation().norm());
    s.true_step.push_back(truth.translation());
    s.ndt_step.push_back(from_zero);
    s.step_error_zero.push_back((from_zero - truth.translation()).norm());
    if (prev_step) s.step_error_true_guess.push_back((estimate(*prev_step) - truth.translation()).norm());
}

void addRates(const Eigen::Isometry3d& step, double seconds, SequenceStats& s) {
    if (!(seconds > 0.0)) return;
    const Eigen::AngleAxisd a(step.linear());
    const Eigen::Vector3d deg_per_s = a.axis() * rad2deg(a.angle()) / seconds;
    s.roll_rate.push_back(std::abs(deg_per_s.x()));
    s.pitch_rate.push_back(std::abs(deg_per_s.y()));
}

// What is left of each value once a least-squares cubic in the step index is removed.
Eigen::VectorXd cubicResidual(const Eigen::VectorXd& v) {
    const Eigen::Index n = v.size();
    Eigen::MatrixXd basis(n, 4);
    for (Eigen::Index k = 0; k < n; ++k) {
        const double t = n > 1 ? 2.0 * double(k) / double(n - 1) - 1.0 : 0.0;
        basis.row(k) << 1.0, t, t * t, t * t * t;
    }
    return v - basis * basis.colPivHouseholderQr().solve(v);
}

}  // namespace

SequenceStats sequenceStats(const io::ScanSequence& scans, const io::Trajectory& gt,
                            const RealismConfig& c, std::size_t first) {
    SequenceStats s;
    if (first > 0 && first >= scans.size())
        throw Error("sim realism", "first scan " + std::to_string(first) +
                                       " is past the sequence's last (" +
                                       std::to_string(scans.size()) + " scans)");
    const std::size_t end = first + std::min(c.scans, scans.size() - first);
    s.scans = end - first;
    const odometry::OdometryConfig paper = odometry::OdometryConfig::paperMode();
    PointCloud prev;
    std::optional<Eigen::Isometry3d> prev_pose, prev_step;
    for (std::size_t i = first; i < end; ++i) {
        const PointCloud raw =
            c.voxel > 0.0 ? voxelDownsample(scans.load(i), c.voxel) : scans.load(i);
        addShape(raw, c, s);
        PointCloud cur = odometry::preprocess(raw, paper);
        const std::optional<Eigen::Isometry3d> pose = eval::interpolate(gt, scans.time(i), 0.5);
        std::optional<Eigen::Isometry3d> step;  // the true motion from the previous scan
        if (pose && prev_pose) step = prev_pose->inverse() * *pose;
        if (step && cur.size() >= 10 && prev.size() >= 10) {
            addStepErrors(cur, prev, *step, prev_step, paper, s);
            addRates(*step, scans.time(i) - scans.time(i - 1), s);
        }
        if (step) prev_step = step;
        prev_pose = pose;
        prev = std::move(cur);
    }
    return s;
}

Eigen::Vector3d referenceStepNoise(const SequenceStats& s) {
    const Eigen::Index n = Eigen::Index(s.true_step.size());
    if (n < 8) return Eigen::Vector3d::Constant(std::nan(""));
    Eigen::Vector3d noise;
    for (int axis = 0; axis < 3; ++axis) {
        Eigen::VectorXd ref(n), ndt(n);
        for (Eigen::Index k = 0; k < n; ++k)
            ref(k) = s.true_step[std::size_t(k)](axis), ndt(k) = s.ndt_step[std::size_t(k)](axis);
        const Eigen::VectorXd r = cubicResidual(ref), e = cubicResidual(ndt);
        const double shared = r.dot(e) / double(n);
        noise(axis) = std::sqrt(std::max(0.0, r.squaredNorm() / double(n) - shared));
    }
    return noise;
}

io::Trajectory folderGroundTruth(const std::string& folder) {
    const fs::path d(folder);
    std::error_code ec;
    if (fs::is_regular_file(d / "gt.tum", ec)) return io::readTum((d / "gt.tum").string());
    if (fs::is_regular_file(d / "poses.txt", ec)) {
        const std::string calib =
            fs::is_regular_file(d / "calib.txt", ec) ? (d / "calib.txt").string() : "";
        const std::string times =
            fs::is_regular_file(d / "times.txt", ec) ? (d / "times.txt").string() : "";
        return io::readKittiPoses((d / "poses.txt").string(), calib, times);
    }
    throw Error(folder,
                "has no ground truth (gt.tum, or KITTI's poses.txt with calib.txt and times.txt)");
}

namespace {

RealismTolerance absolute(double v) { return {RealismTolerance::Kind::Absolute, v, false}; }
RealismTolerance factor(double v, bool both = false) {
    return {RealismTolerance::Kind::Factor, v, both};
}

bool withinOne(double real, double simulated, const RealismTolerance& t) {
    if (std::isnan(real) || std::isnan(simulated)) return false;
    const double slack = 1e-9;  // a share exactly 0.1 off is within ±0.1 despite rounding
    if (t.kind == RealismTolerance::Kind::Absolute)
        return std::abs(simulated - real) <= t.value + slack;
    if (real <= 0.0 || simulated <= 0.0) return real == simulated;
    return std::max(simulated / real, real / simulated) <= t.value + slack;
}

// The simulated step errors (NDT's estimate from zero motion less the reference's step) as a
// reference with the real one's own noise would see them: each error plus Gaussian noise of the variance the real reference has beyond the simulated one's,
// 20 deterministic draws per step; the errors as they are when there is none (or too few steps
// to tell).
std::vector<double> throughNoisierReference(const SequenceStats& simulated,
                                            const Eigen::Vector3d& real_noise,
                                            const Eigen::Vector3d& simulated_noise) {
    std::vector<Eigen::Vector3d> errors;
    for (std::size_t k = 0; k < simulated.ndt_step.size(); ++k)
        errors.push_back(simulated.ndt_step[k] - simulated.true_step[k]);
    std::vector<double> out;
    Eigen::Vector3d extra = Eigen::Vector3d::Zero();
    if (real_noise.allFinite() && simulated_noise.allFinite())
        extra = (real_noise.cwiseAbs2() - simulated_noise.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    if (extra.isZero()) {
        for (const Eigen::Vector3d& e : errors) out.push_back(e.norm());
        return out;
    }
    Rng rng(0x6e6f697365);
    for (int draw = 0; draw < 20; ++draw)
        for (const Eigen::Vector3d& e : errors)
            out.push_back((e + Eigen::Vector3d(rng.normal(0.0, extra.x()), rng.normal(0.0, extra.y()),
                                               rng.normal(0.0, extra.z())))
                              .norm());
    return out;
}

}  // namespace

bool RealismRow::within() const {
    if (tolerance.kind == RealismTolerance::Kind::None) return true;
    return withinOne(real.median, simulated.median, tolerance) &&
           (!tolerance.both_quantiles || withinOne(real.p90, simulated.p90, tolerance));
}

std::string RealismRow::verdict() const {
    return tolerance.kind == RealismTolerance::Kind::None ? "" : within() ? "yes" : "no";
}

std::string RealismRow::toleranceText() const {
    switch (tolerance.kind) {
        case RealismTolerance::Kind::Absolute: return "±" + eval::formatStatistic(tolerance.value);
        case RealismTolerance::Kind::Factor:
            return "×" + eval::formatStatistic(tolerance.value) +
                   (tolerance.both_quantiles ? " (median, p90)" : "");
        default: return "";
    }
}

std::vector<RealismRow> compareRealism(const SequenceStats& r, const SequenceStats& m,
                                       const RealismConfig& c) {
    const auto row = [](std::string name, const std::vector<double>& real,
                        const std::vector<double>& sim, RealismTolerance t) {
        return RealismRow{std::move(name), eval::spread(real), eval::spread(sim), t};
    };
    std::vector<RealismRow> rows = {
        row("points per scan", r.points, m.points, factor(1.5)),
        row("ground share", r.ground_share, m.ground_share, absolute(0.1)),
        row("cells linear", r.linear, m.linear, absolute(0.1)),
        row("cells planar", r.planar, m.planar, absolute(0.1)),
        row("cells scattered", r.scattered, m.scattered, absolute(0.1)),
        row("degeneracy ratio t", r.ratio_t, m.ratio_t, factor(2.0)),
        row("degeneracy ratio r", r.ratio_r, m.ratio_r, factor(2.0)),
    };
    for (std::size_t b = 0; b < r.range_share.size() && b < m.range_share.size(); ++b) {
        const std::string lo = b == 0 ? "0" : std::to_string(int(c.shape.range_edges[b - 1]));
        const std::string hi =
            b < c.shape.range_edges.size() ? std::to_string(int(c.shape.range_edges[b])) : "inf";
        rows.push_back(row("range " + lo + "-" + hi + " m", r.range_share[b], m.range_share[b],
                           absolute(0.1)));
    }
    rows.push_back(row("step length m", r.step_length, m.step_length, {}));
    rows.push_back(row("NDT step error m, from zero motion", r.step_error_zero,
                       m.step_error_zero, factor(2.0, true)));
    rows.push_back(row("NDT step error m, from the true step", r.step_error_true_guess,
                       m.step_error_true_guess, factor(2.0, true)));
    const Eigen::Vector3d noise_r = referenceStepNoise(r), noise_m = referenceStepNoise(m);
    rows.push_back(row("reference's own step noise m", {noise_r.norm()}, {noise_m.norm()}, {}));
    rows.push_back(row("NDT step error m, from zero motion, reference as noisy as the real",
                       r.step_error_zero, throughNoisierReference(m, noise_r, noise_m),
                       factor(2.0, true)));
    rows.push_back(row("reference roll rate deg/s", r.roll_rate, m.roll_rate, factor(2.0, true)));
    rows.push_back(row("reference pitch rate deg/s", r.pitch_rate, m.pitch_rate, factor(2.0, true)));
    return rows;
}

}  // namespace ndtslam::sim
