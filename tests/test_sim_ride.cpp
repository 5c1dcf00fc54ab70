// The body's ride (sim/ride.hpp) against KITTI 00's reference, and the realism report's
// estimate of a reference's own step noise (sim/realism.hpp) on steps whose noise is known.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/realism.hpp"
#include "ndtslam/sim/ride.hpp"
#include "ndtslam/sim/scenario.hpp"

using namespace ndtslam;

namespace {

// Roll and pitch of R = Ry(pitch) Rx(roll), the ride's order.
Eigen::Vector2d rollPitch(const Eigen::Isometry3d& T) {
    const Eigen::Matrix3d& R = T.linear();
    return {std::atan2(R(2, 1), R(2, 2)), -std::asin(R(2, 0))};
}

double rms(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return std::sqrt(s / double(v.size()));
}

double p90OfMagnitude(std::vector<double> v) {
    for (double& x : v) x = std::abs(x);
    std::sort(v.begin(), v.end());
    return v[std::size_t(0.9 * double(v.size()))];
}

double lagOneCorrelation(const std::vector<double>& v) {
    double a = 0.0, b = 0.0;
    for (std::size_t k = 0; k + 1 < v.size(); ++k) a += v[k] * v[k + 1], b += v[k] * v[k];
    return a / b;
}

}  // namespace

// What a cubic trend over each run of `window` values leaves (RMS over all runs).
double detrendedRms(const std::vector<double>& v, std::size_t window) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t start = 0; start + window <= v.size(); start += window) {
        const Eigen::Index n_window = Eigen::Index(window);
        Eigen::MatrixXd basis(n_window, 4);
        Eigen::VectorXd y(n_window);
        for (std::size_t k = 0; k < window; ++k) {
            const double t = 2.0 * double(k) / double(window - 1) - 1.0;
            basis.row(Eigen::Index(k)) << 1.0, t, t * t, t * t * t;
            y(Eigen::Index(k)) = v[start + k];
        }
        sum += (y - basis * basis.colPivHouseholderQr().solve(y)).squaredNorm(), n += window;
    }
    return std::sqrt(sum / double(n));
}

// KITTI 00's reference over its 2,882 steps that turn less than 3 deg/s (poses/00.txt in the
// LiDAR frame): roll rates of RMS 1.54 deg/s (what RideConfig asks for), a |rate| 90th
// percentile of 2.45 deg/s and a correlation of 0.55 between successive steps' rates, which
// follow from the body modes (1.3 Hz, damping 0.3) and were not fitted. Driving straight at
// 9.6 m/s, the vertical component of each step in the sensor's frame varies by 1.7 mm in
// KITTI's frames 13-99 (what its reference shares with NDT, a cubic trend over the 86 steps
// removed; 0.5-2.1 mm with KISS-ICP over three stretches). 1,000 s of 0.1 s steps.
TEST(Ride, RatesAreKittisAtSpeed) {
    const sim::Ride ride(sim::RideConfig{}, 1000.0, 7);
    const double v = 9.6;
    auto pose = [&](double t) {
        return Eigen::Translation3d(v * t, 0.0, 0.0) * ride.pose(t, v);
    };
    std::vector<double> roll, vertical;
    for (int k = 0; k < 10000; ++k) {
        const Eigen::Isometry3d a = pose(0.1 * k), b = pose(0.1 * (k + 1));
        roll.push_back(rad2deg(rollPitch(b).x() - rollPitch(a).x()) / 0.1);
        vertical.push_back((a.inverse() * b).translation().z());
    }
    const double wobble = detrendedRms(vertical, 86);
    std::printf("roll rate: rms %.2f, p90 %.2f deg/s, lag-1 correlation %.2f; vertical step %.2f mm\n",
                rms(roll), p90OfMagnitude(roll), lagOneCorrelation(roll), 1000.0 * wobble);
    EXPECT_NEAR(rms(roll), 1.54, 0.1);
    EXPECT_NEAR(p90OfMagnitude(roll), 2.45, 0.4);
    EXPECT_NEAR(lagOneCorrelation(roll), 0.55, 0.12);
    EXPECT_GT(wobble, 0.0005);
    EXPECT_LT(wobble, 0.0025);
}

// A car at rest stands still; below full speed the ride fades in proportion to the speed;
// scale 0 is a rigid body; a scale out of range is refused naming the option.
TEST(Ride, FadesWithTheSpeedAndStandsStillAtRest) {
    const sim::RideConfig c;
    const sim::Ride ride(c, 20.0, 3);
    for (double t : {1.0, 7.3, 15.5}) {
        const Eigen::Vector2d full = rollPitch(ride.pose(t, 2.0 * c.full_speed)),
                              half = rollPitch(ride.pose(t, 0.5 * c.full_speed));
        EXPECT_GT(full.norm(), 0.0);
        EXPECT_NEAR(rollPitch(ride.pose(t, c.full_speed)).x(), full.x(), 1e-15);
        EXPECT_NEAR(half.x(), 0.5 * full.x(), 1e-12);
        EXPECT_NEAR(half.y(), 0.5 * full.y(), 1e-12);
        EXPECT_TRUE(ride.pose(t, 0.0).isApprox(Eigen::Isometry3d::Identity()));
        EXPECT_TRUE(ride.pose(t, 0.0).translation().isZero());
    }
    sim::RideConfig rigid;
    rigid.scale = 0.0;
    EXPECT_TRUE(sim::Ride(rigid, 20.0, 3).pose(5.0, 10.0).isApprox(Eigen::Isometry3d::Identity()));
    sim::RideConfig wild;
    wild.scale = 9.0;
    try {
        sim::Ride(wild, 20.0, 3);
        ADD_FAILURE() << "scale 9 accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--ride"), std::string::npos) << e.what();
    }
}

// The ego's pose is the road's with the ride on top: the sensor's height above the road stays
// within a few mm (the ride rotates about the ground point below it), its attitude differs.
TEST(Ride, EgoRidesOnTheRoad) {
    sim::ScenarioConfig cfg = sim::scenarioPreset(sim::kRealismScenario);
    cfg.duration = 20.0;
    const sim::Scenario sc = sim::makeScenario(cfg);
    cfg.ride.scale = 0.0;
    const sim::Scenario rigid = sim::makeScenario(cfg);
    double largest_tilt = 0.0;
    for (double t = 2.0; t < 20.0; t += 0.37) {
        const Eigen::Isometry3d a = sc.lidarPose(t), b = rigid.lidarPose(t);
        EXPECT_NEAR(a.translation().z(), b.translation().z(), 0.005) << t;
        largest_tilt = std::max(largest_tilt, Eigen::AngleAxisd(b.linear().transpose() * a.linear()).angle());
    }
    EXPECT_GT(rad2deg(largest_tilt), 0.1);
    EXPECT_LT(rad2deg(largest_tilt), 3.0);
}

// Steps whose reference carries white noise of 8, 2 and 5 mm (x, y, z) and a matcher with its
// own of 6 mm, over a drive that speeds up and turns (a cubic trend and a wave): the estimate
// finds the reference's noise and not the matcher's; an exact reference gets (nearly) none.
TEST(RealismReferenceNoise, FindsTheReferencesOwnNoise) {
    sim::SequenceStats noisy, exact;
    sim::Rng rng(11);
    const Eigen::Vector3d reference_sd(0.008, 0.002, 0.005);
    for (int k = 0; k < 400; ++k) {
        const double u = k / 400.0;
        const Eigen::Vector3d truth(0.6 + 0.4 * u * u - 0.2 * u * u * u, 0.02 * std::sin(0.3 * k),
                                    0.003 * std::cos(0.2 * k));
        const Eigen::Vector3d matcher = truth + Eigen::Vector3d(rng.normal(0, 0.006), rng.normal(0, 0.006),
                                                                rng.normal(0, 0.006));
        const Eigen::Vector3d reference = truth + Eigen::Vector3d(rng.normal(0, reference_sd.x()),
                                                                  rng.normal(0, reference_sd.y()),
                                                                  rng.normal(0, reference_sd.z()));
        noisy.true_step.push_back(reference), noisy.ndt_step.push_back(matcher);
        exact.true_step.push_back(truth), exact.ndt_step.push_back(matcher);
    }
    const Eigen::Vector3d found = sim::referenceStepNoise(noisy);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(found(a), reference_sd(a), 0.0015) << a;
    EXPECT_LT(sim::referenceStepNoise(exact).norm(), 0.002);
    sim::SequenceStats few;
    few.true_step = {Eigen::Vector3d::Ones()}, few.ndt_step = few.true_step;
    EXPECT_TRUE(std::isnan(sim::referenceStepNoise(few).x()));
}

// The simulated errors seen through the real reference's noise: exact simulated steps (zero
// error) against a reference of 5 mm on each axis are |N(0, 5 mm I)|, whose median is 1.538
// sigma (the Maxwell distribution's).
TEST(RealismReferenceNoise, SimulatedErrorsSeenThroughTheRealReference) {
    sim::SequenceStats real, simulated;
    sim::Rng rng(5);
    for (int k = 0; k < 300; ++k) {
        const Eigen::Vector3d truth(0.9, 0.01 * std::sin(0.1 * k), 0.0);
        const Eigen::Vector3d noise(rng.normal(0, 0.005), rng.normal(0, 0.005), rng.normal(0, 0.005));
        real.true_step.push_back(truth + noise), real.ndt_step.push_back(truth);
        real.step_error_zero.push_back(noise.norm());
        simulated.true_step.push_back(truth), simulated.ndt_step.push_back(truth);
        simulated.step_error_zero.push_back(0.0);
    }
    for (const sim::RealismRow& row : sim::compareRealism(real, simulated, sim::RealismConfig{})) {
        if (row.statistic.rfind("NDT step error m, from zero motion, reference", 0) == 0) {
            EXPECT_NEAR(row.simulated.median, 1.538 * 0.005, 0.0006);
            EXPECT_TRUE(row.within());
        }
        if (row.statistic == "NDT step error m, from zero motion") {
            EXPECT_FALSE(row.within());
        }
    }
}
