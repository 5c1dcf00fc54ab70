// The simulator's sensor model and street texture, each against values derived by hand, and
// the two realism claims guarded: simulated scans shaped like KITTI's, and paper-mode NDT no
// longer stalling at zero motion on a sparse street.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/sensor_model.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;
namespace fs = std::filesystem;

// HDL-64E: two blocks of 32 lasers, 1/3 deg apart above -8.33 deg and 1/2 deg below.
TEST(SensorModel, Hdl64eHasTwoBlocksOfLasers) {
    const std::vector<double> e = sim::laserElevationsDeg(sim::lidarPreset("hdl64e"));
    ASSERT_EQ(e.size(), 64u);
    EXPECT_NEAR(e[0], 2.0, 1e-12);
    EXPECT_NEAR(e[1] - e[0], -1.0 / 3.0, 1e-12);
    EXPECT_NEAR(e[31], 2.0 - 31.0 / 3.0, 1e-12);
    EXPECT_NEAR(e[33] - e[32], -0.5, 1e-12);
    EXPECT_NEAR(e[63], -24.33, 1e-12);
    const std::vector<double> v = sim::laserElevationsDeg(sim::lidarPreset("vlp16"));
    ASSERT_EQ(v.size(), 16u);
    EXPECT_NEAR(v[1] - v[0], 2.0, 1e-12);  // evenly spaced over +-15 deg
}

// Offsets: rays off by about the configured spread, reported angles exactly the nominal ones.
TEST(SensorModel, LaserOffsetsHaveTheConfiguredSpread) {
    sim::LidarConfig l = sim::lidarPreset("hdl64e");
    const sim::LaserTable t = sim::laserTable(l, 7);
    double ss = 0.0;
    for (std::size_t i = 0; i < 64; ++i) {
        EXPECT_NEAR(t.reported_elevation[i], deg2rad(l.elevations_deg[i]), 1e-12);
        const double d = rad2deg(t.ray_elevation[i] - t.reported_elevation[i]);
        ss += d * d + std::pow(rad2deg(t.ray_azimuth_offset[i]), 2);
    }
    const double sd = std::sqrt(ss / 128.0);
    EXPECT_GT(sd, 0.07);  // 128 draws of sd 0.1: within 0.07-0.13 but for 1 in 10^5
    EXPECT_LT(sd, 0.13);
    l.laser_offset_sd_deg = 0.0;
    const sim::LaserTable exact = sim::laserTable(l, 7);
    EXPECT_EQ(exact.ray_elevation, exact.reported_elevation);
}

// Range noise by hand: 1 cm head on; at 20 m and 80 deg incidence 1 cm + 0.04 x 0.002 x 20 x
// tan(80 deg) = 1.907 cm.
TEST(SensorModel, RangeNoiseGrowsWithRangeAndIncidence) {
    const sim::LidarConfig l = sim::lidarPreset("hdl64e");
    EXPECT_NEAR(sim::rangeSigma(l, 20.0, 1.0), 0.01, 1e-12);
    EXPECT_NEAR(sim::rangeSigma(l, 20.0, std::cos(deg2rad(80.0))),
                0.01 + 0.04 * 0.002 * 20.0 * std::tan(deg2rad(80.0)), 1e-12);
}

// Reach sqrt(rho cos^0.3 / 0.8) x 120 m: a 0.8 target head on returns half the time at 120 m,
// pavement (0.12) at 46.5 m; a surface seen edge on never returns.
TEST(SensorModel, ReturnsFadeWithReflectivityIncidenceAndRange) {
    const sim::LidarConfig l = sim::lidarPreset("hdl64e");
    EXPECT_NEAR(sim::detectionProbability(l, 0.8, 1.0, 120.0), 0.5, 1e-12);
    const double pavement = 120.0 * std::sqrt(0.12 / 0.8);
    EXPECT_NEAR(sim::detectionProbability(l, 0.12, 1.0, pavement), 0.5, 1e-12);
    EXPECT_NEAR(sim::detectionProbability(l, 0.12, 1.0, pavement / 2), 1.0 / (1.0 + 1.0 / 16), 1e-12);
    EXPECT_EQ(sim::detectionProbability(l, 0.5, 0.0, 10.0), 0.0);
}

// The cast decides each return with bounds on the incidence term; the decision is the
// probability's, on draws spread over every regime (near, at the reach, far; grazing to head on).
TEST(SensorModel, ReturnDecisionIsTheProbabilitys) {
    const sim::LidarConfig l = sim::lidarPreset("hdl64e");
    sim::Rng rng(7);
    int agree = 0, detected = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double refl = rng.uniform(0.0, 1.0), cosi = rng.uniform(0.0, 1.0);
        const double range = rng.uniform(0.0, 160.0), u = rng.uniform(0.0, 1.0);
        const bool expected = u < sim::detectionProbability(l, refl, cosi, range);
        agree += sim::returnDetected(l, refl, cosi, range, u) == expected;
        detected += expected;
    }
    EXPECT_EQ(agree, n);
    EXPECT_GT(detected, n / 10);
    EXPECT_LT(detected, n - n / 10);
}

// An edge between a wall at 10 m and one at 20 m: the beam whose footprint covers it reports a
// range between the two, by the share of its footprint beyond the edge; far from edges nothing
// changes. Divergence 2 mrad over a 4 mrad step: footprints cover a quarter step each side.
TEST(SensorModel, MixedPixelsSitBetweenTheTwoSurfaces) {
    std::vector<double> r = {10, 10, 20, 20, 20, 10};
    const std::vector<double> at = {0.5, 0.1, 0.5, 0.5, 0.9, 0.5};
    sim::mixEdges(r, 0.002, 0.004, 0.3, [&](std::size_t j) { return at[j]; });
    EXPECT_EQ(r[0], 10.0);
    EXPECT_NEAR(r[1], 10.0 + 10.0 * (0.25 - 0.1) / 0.5, 1e-12);  // edge 0.1 step past beam 1
    EXPECT_EQ(r[2], 20.0);
    EXPECT_EQ(r[3], 20.0);
    EXPECT_NEAR(r[5], 10.0 + 10.0 * (0.9 - 0.75) / 0.5, 1e-12);  // edge 0.1 step before beam 5
    std::vector<double> gap = {10, 0, 20};  // no return beside: nothing to mix
    sim::mixEdges(gap, 0.002, 0.004, 0.3, [](std::size_t) { return 0.0; });
    EXPECT_EQ(gap, (std::vector<double>{10, 0, 20}));
}

// Foliage: leaf count from the mean free path, V x 2 / (path x leaf area), and every leaf
// inside the ellipsoid (its centre, so vertices within a leaf's radius of it).
TEST(SensorModel, FoliageHasTheLeavesItsFreePathNeeds) {
    sim::Mesh m;
    m.addFoliage({0, 0, 5}, {2, 2, 1.5}, 0.8, 0.3, 42);
    const double volume = 4.0 / 3.0 * kPi * 2 * 2 * 1.5;
    const double leaf_area = 0.75 * std::sqrt(3.0) * 0.09;
    EXPECT_EQ(m.triangles.size(), std::size_t(std::lround(volume * 2.0 / (0.8 * leaf_area))));
    for (const auto& v : m.vertices) {
        const Eigen::Vector3d p = v.cast<double>() - Eigen::Vector3d(0, 0, 5);
        EXPECT_LE(std::pow(p.x() / 2.3, 2) + std::pow(p.y() / 2.3, 2) + std::pow(p.z() / 1.8, 2), 1.0);
    }
}

// The road's unevenness: fixed in the world, about 2.2 cm on the carriageway (1 and 2 cm at
// two wavelengths) and 3 cm off it.
TEST(SensorModel, GroundRoughnessIsFixedAndOfItsSize) {
    const sim::Scenario sc = sim::makeScenario(sim::scenarioPreset("exp5-suburban-normal"));
    EXPECT_EQ(sc.city.groundRoughness(3.3, 1.1), sc.city.groundRoughness(3.3, 1.1));
    double road = 0.0, verge = 0.0;
    const int n = 4000;
    const double side = sc.city.config.carriageway / 2.0 + 1.0;  // on the sidewalk
    for (int i = 0; i < n; ++i) {
        road += std::pow(sc.city.groundRoughness(0.37 * i, 0.5), 2);
        verge += std::pow(sc.city.groundRoughness(0.37 * i, side), 2);
    }
    EXPECT_NEAR(std::sqrt(road / n), std::hypot(0.01, 0.02), 0.008);
    EXPECT_NEAR(std::sqrt(verge / n), 0.03, 0.01);
}

// Window panes on a wall: 0.9-2.3 m of each 3 m floor, the middle `window_share` of each 3 m
// bay; none on roofs. Over a wall the glazed share is 1.4 / 3 x the share.
TEST(SensorModel, WindowPanesCoverTheirShareOfAWall) {
    sim::City city = sim::generateCity(sim::cityPreset(sim::Urbanization::Suburban), 1, 300.0);
    city.config.window_share = 0.5;
    const Eigen::Vector3d east(1, 0, 0), north(0, 1, 0), up(0, 0, 1);
    const auto at = [&](double x, double y, double height) {
        return Eigen::Vector3d(x, y, city.groundHeight(x, y) + height);
    };
    EXPECT_TRUE(city.onPane(at(10.0, 31.5, 4.5), east));    // bay middle, floor 2 at 1.5 m
    EXPECT_FALSE(city.onPane(at(10.0, 30.2, 4.5), east));   // beside the pane (0.75 m either side)
    EXPECT_FALSE(city.onPane(at(10.0, 31.5, 3.5), east));   // below the sill (0.5 m up the floor)
    EXPECT_TRUE(city.onPane(at(31.5, 10.0, 7.5), north));   // a wall facing north: along x
    EXPECT_FALSE(city.onPane(at(31.5, 10.0, 7.5), up));     // a roof
    int glazed = 0, n = 0;
    for (double along = 0.05; along < 30.0; along += 0.1)
        for (double h = 0.05; h < 30.0; h += 0.1, ++n) glazed += city.onPane(at(12.0, along, h), -east);
    EXPECT_NEAR(double(glazed) / n, 1.4 / 3.0 * 0.5, 0.01);
    city.config.window_share = 0.0;
    EXPECT_FALSE(city.onPane(at(10.0, 31.5, 4.5), east));
}

// Glass in a scan: with ribbon windows, beams on panes are lost half the time and otherwise
// return from behind the facade, so a dense street gives fewer points than with solid walls,
// and fewer than half of them are lost (not every return is on a pane).
TEST(SensorModel, GlassLosesHalfTheBeamsOnItsPanes) {
    sim::ScenarioConfig c = sim::scenarioPreset("exp3-dense-normal");
    c.duration = 2.0;
    const sim::Scenario glazed = sim::makeScenario(c);
    sim::Scenario solid = sim::makeScenario(c);
    solid.city.config.window_share = 0.0;
    const std::size_t with = sim::LidarSimulator(glazed).scan(5).size();
    const std::size_t without = sim::LidarSimulator(solid).scan(5).size();
    EXPECT_LT(with, without);
    EXPECT_GT(with, without / 2);
}

// The stall: on a smooth road the laser rings fall on the same ranges in every scan and
// scan-to-scan NDT holds the car near zero motion. With the road's unevenness and the
// sensor's effects, paper mode must follow a 60 s sparse drive to within 10 % of its length.
TEST(SimRealism, PaperModeFollowsASixtySecondSparseDrive) {
    sim::ScenarioConfig cfg = sim::scenarioPreset("exp1-sparse-normal");
    cfg.duration = 60.0;
    const sim::Scenario sc = sim::makeScenario(cfg);
    const sim::LidarSimulator lidar(sc);
    odometry::Odometry odo(odometry::OdometryConfig::paperMode());
    const Eigen::Isometry3d first = sc.lidarPose(sc.scanTime(0));
    double true_path = 0.0, estimated_path = 0.0;
    Eigen::Isometry3d prev_true = first, prev_est = Eigen::Isometry3d::Identity(),
                      est = Eigen::Isometry3d::Identity();
    for (int k = 0; k < sc.scans(); ++k) {
        est = odo.process(sc.scanTime(k), lidar.scan(k)).T_world_sensor;
        const Eigen::Isometry3d truth = sc.lidarPose(sc.scanTime(k));
        true_path += (truth.translation() - prev_true.translation()).norm();
        estimated_path += (est.translation() - prev_est.translation()).norm();
        prev_true = truth, prev_est = est;
    }
    const double end_error =
        (est.translation() - (first.inverse() * prev_true).translation()).norm();
    std::printf("paper mode, 60 s sparse drive: %.0f of %.0f m driven, end error %.1f m\n",
                estimated_path, true_path, end_error);
    EXPECT_GT(true_path, 300.0);
    EXPECT_NEAR(estimated_path / true_path, 1.0, 0.1);
}

// The shape of KITTI's scans (tests/data, frames 0-30 of sequence 00 at 0.2 m voxels) against
// the kitti-residential street at speed (scans 120-179): each shape statistic within the
// tolerance `ndtslam realism` states, on the included frames from 13 on (before, the scans
// contradict KITTI's reference), and the paper NDT's step errors within ×2 of KITTI's at the
// median and the 90th percentile (0.59 and 0.74 of KITTI's from zero motion; on 60 frames 0.56
// and 0.50 against the exact reference, 0.82 and 0.89 through one as noisy as KITTI's). The
// degeneracy ratios and the reference's noise and rates (KITTI's 17 steps here ride calmly: a
// roll rate median of 0.36 deg/s) are printed, not asserted.
TEST(SimRealism, KittiResidentialScansAreShapedLikeKittis) {
    TempDir d;
    const CommandResult s = runCommand("simulate --scenario kitti-residential --duration 18 --quiet --out '" +
                                       d.file("sim") + "'");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const CommandResult r = runCommand("realism '" + dataPath("kitti00/seq") + "' '" + d.file("sim") +
                                       "' --scans 60 --real-from 13 --sim-from 120 --voxel 0.2 --quiet --out '" +
                                       d.file("out") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(readFile(d.file("out/realism.json")));
    int shape_rows = 0, step_rows = 0;
    for (const auto& row : j) {
        const std::string name = row["statistic"];
        std::printf("%-40s real %.3f simulated %.3f\n", name.c_str(),
                    row["real"]["median"].get<double>(), row["simulated"]["median"].get<double>());
        if (name.rfind("NDT", 0) == 0) {
            EXPECT_TRUE(row["within"].get<bool>()) << name;
            ++step_rows;
            continue;
        }
        if (name.rfind("degeneracy", 0) == 0 || name.rfind("reference", 0) == 0 ||
            name == "step length m")
            continue;
        ++shape_rows;
        EXPECT_TRUE(row["within"].get<bool>()) << name;
    }
    EXPECT_EQ(shape_rows, 10);
    EXPECT_EQ(step_rows, 3);
}

// Bad options: one line naming the option, exit code 2, nothing written; a camber asked for
// is kept in scenario.json for the replay.
TEST(SimRealism, BadSensorAndComparisonOptionsAreRejected) {
    TempDir d;
    const CommandResult offsets = runCommand("simulate --scenario kitti-residential --duration 0.3 "
                                             "--laser-offsets 5 --quiet --out '" + d.file("bad") + "'");
    EXPECT_EQ(offsets.exit_code, 2);
    EXPECT_NE(offsets.err.find("--laser-offsets"), std::string::npos) << offsets.err;
    EXPECT_FALSE(fs::exists(d.file("bad")));
    const CommandResult camber = runCommand("simulate --scenario kitti-residential --duration 0.3 "
                                            "--camber 12 --quiet --out '" + d.file("bad") + "'");
    EXPECT_EQ(camber.exit_code, 2);
    EXPECT_NE(camber.err.find("--camber"), std::string::npos) << camber.err;
    EXPECT_FALSE(fs::exists(d.file("bad")));
    // A replayed folder (no scans) is cast again with its camber, the preset's 2.5 % unless
    // asked for another, a flat road too.
    ASSERT_EQ(runCommand("simulate --scenario kitti-residential --duration 0.3 --camber 1.5 --no-scans "
                         "--quiet --out '" + d.file("sim") + "'").exit_code, 0);
    EXPECT_NEAR(sim::readScenarioConfig(d.file("sim")).camber, 0.015, 1e-12);
    ASSERT_EQ(runCommand("simulate --scenario kitti-residential --duration 0.3 --camber 0 --no-scans "
                         "--quiet --out '" + d.file("flat") + "'").exit_code, 0);
    EXPECT_EQ(sim::readScenarioConfig(d.file("flat")).camber, 0.0);
    ASSERT_EQ(runCommand("simulate --scenario kitti-residential --duration 0.3 --no-scans "
                         "--quiet --out '" + d.file("preset") + "'").exit_code, 0);
    EXPECT_NEAR(sim::readScenarioConfig(d.file("preset")).camber, 0.025, 1e-12);
    const CommandResult past = runCommand("realism '" + dataPath("kitti00/seq") + "' '" + d.file("sim") +
                                          "' --sim-from 3 --quiet --out '" + d.file("out") + "'");
    EXPECT_EQ(past.exit_code, 2);
    EXPECT_NE(past.err.find("--sim-from"), std::string::npos) << past.err;
    const CommandResult real_past = runCommand("realism '" + dataPath("kitti00/seq") + "' '" + d.file("sim") +
                                               "' --real-from 31 --quiet --out '" + d.file("out") + "'");
    EXPECT_EQ(real_past.exit_code, 2);
    EXPECT_NE(real_past.err.find("--real-from"), std::string::npos) << real_past.err;
    EXPECT_FALSE(fs::exists(d.file("out")));
}
