// The simulator against geometry derived by hand, the urban module's skyplot, the paper's
// traffic definition, and its own files read back through io.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "ndtslam/urban/buildings_io.hpp"
#include "ndtslam/urban/skyplot.hpp"
#include "ndtslam/urban/traffic.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {

sim::ScenarioConfig shortPreset(const std::string& name, double duration) {
    sim::ScenarioConfig c = sim::scenarioPreset(name);
    c.duration = duration;
    return c;
}

}  // namespace

TEST(Sim, SameSeedSameFilesOtherSeedOtherCity) {
    TempDir d;
    const sim::ScenarioConfig c = shortPreset("exp6-suburban-dense", 0.5);
    sim::writeSimulation(sim::makeScenario(c), d.file("a"));
    sim::writeSimulation(sim::makeScenario(c), d.file("b"));
    const auto files = listFiles(d.file("a/velodyne"));
    ASSERT_EQ(files.size(), 5u);
    for (const std::string f : {"gt.tum", "gt_llh.csv", "buildings.geojson", "scenario.json", "times.txt"})
        EXPECT_EQ(readFile(d.file("a/") + f), readFile(d.file("b/") + f)) << f;
    for (const auto& f : files) EXPECT_EQ(readFile(d.file("a/velodyne/") + f), readFile(d.file("b/velodyne/") + f)) << f;
    sim::ScenarioConfig other = c;
    other.seed = 2;
    EXPECT_NE(readFile(d.file("a/buildings.geojson")).size(), 0u);
    sim::writeSimulation(sim::makeScenario(other), d.file("c"), false);
    EXPECT_NE(readFile(d.file("a/buildings.geojson")), readFile(d.file("c/buildings.geojson")));
}

// Eq 13-14 by the urban module along each preset's whole route: the class the preset names.
TEST(Sim, EveryPresetRouteIsInItsUrbanizationClass) {
    const urban::SkyplotConfig cfg;
    for (const std::string& name : sim::presetNames()) {
        const sim::Scenario sc = sim::makeScenario(sim::scenarioPreset(name));
        const urban::BuildingIndex index(sc.city.buildings);
        double sum = 0.0, zmin = 1e9, zmax = -1e9;
        int n = 0;
        for (int k = 0; k < sc.scans(); k += 20, ++n) {
            const Eigen::Vector3d p = sc.lidarPose(sc.scanTime(k)).translation();
            sum += urban::urbanization(urban::skyplot(index, p, cfg));
            zmin = std::min(zmin, p.z()), zmax = std::max(zmax, p.z());
        }
        // Slopes and the ramp exercise altitude on every route.
        EXPECT_GT(zmax - zmin, 1.5) << name;
        const double mean = sum / n;
        const std::string expected = name.find("sparse") != std::string::npos ? "sparse"
                                     : name.find("suburban") != std::string::npos ? "sub-urban" : "dense-urban";
        EXPECT_EQ(urban::urbanClass(mean, cfg), expected) << name << ": " << mean << " deg";
    }
}

// The paper's definition: normal 2-5 vehicles around the ego, dense 8-12, at every scan.
TEST(Sim, VehicleCountsPerScanInThePaperRange) {
    for (const std::string& name : sim::presetNames()) {
        const sim::Scenario sc = sim::makeScenario(sim::scenarioPreset(name));
        const bool dense = name.find("-dense") != std::string::npos && name.rfind("-dense") + 6 == name.size();
        const int lo = dense ? 8 : 2, hi = dense ? 12 : 5;
        int buses = 0;
        for (const auto& a : sc.actors) buses += a.type == 3 ? 1 : 0;
        EXPECT_GT(buses, 0) << name << ": no double-decker bus";
        for (int k = 0; k < sc.scans(); ++k) {
            const int n = sc.vehiclesAround(sc.scanTime(k));
            ASSERT_GE(n, lo) << name << " scan " << k;
            ASSERT_LE(n, hi) << name << " scan " << k;
        }
    }
}

// A ray straight at a building wall from 10 m returns 10 m (float precision).
TEST(Sim, RayToAKnownWallReturnsItsExactRange) {
    const sim::Scenario sc = sim::makeScenario(shortPreset("exp3-dense-normal", 1.0));
    const sim::LidarSimulator lidar(sc);
    int checked = 0;
    for (const urban::Building& b : sc.city.buildings) {
        const auto& r = b.rings[0];
        const Eigen::Vector2d a = r[0], c = r[1], mid = 0.5 * (a + c);
        const Eigen::Vector2d edge = (c - a).normalized(), outward(edge.y(), -edge.x());  // ring is CCW
        const Eigen::Vector2d o = mid + 10.0 * outward;
        const double z = sc.city.groundHeight(mid.x(), mid.y()) + 2.0;
        const double range = lidar.castStatic({o.x(), o.y(), z}, {-outward.x(), -outward.y(), 0.0});
        // Another building or a tree may stand in between; those rays are not counted.
        if (range > 0 && range < 9.0) continue;
        EXPECT_NEAR(range, 10.0, 2e-3) << b.id;
        if (++checked == 20) break;
    }
    EXPECT_EQ(checked, 20);
    // Straight up from a street: open sky, nothing hit.
    EXPECT_LT(lidar.castStatic(sc.lidarPose(0.05).translation(), {0, 0, 1}), 0.0);
}

// Points of a written scan, moved into the world by the written GT pose, lie on the ground
// (analytic height) or on a building's walls and roof; a pose 0.3 m off does not fit.
TEST(Sim, ScanTransformedByGroundTruthLandsOnTheCityModel) {
    TempDir d;
    sim::ScenarioConfig c = shortPreset("exp5-suburban-normal", 3.0);
    c.vehicles_min = 0, c.vehicles_max = 0;  // no traffic: every point is on the city model
    c.lidar.distortion = false;
    const sim::Scenario sc = sim::makeScenario(c);
    sim::writeSimulation(sc, d.file("s"));
    const io::Trajectory gt = io::readTum(d.file("s/gt.tum"));
    ASSERT_EQ(gt.size(), 30u);
    const PointCloud scan = io::readPointCloud(d.file("s/velodyne/000025.bin"));
    ASSERT_GT(scan.size(), 30000u);
    auto onModel = [&](const Eigen::Isometry3d& T) {
        std::size_t on = 0;
        for (const auto& p : scan.points) {
            const Eigen::Vector3d w = T * p.cast<double>();
            bool ok = std::abs(w.z() - sc.city.groundHeight(w.x(), w.y())) < 0.08;
            for (const urban::Building& b : sc.city.buildings) {
                if (ok) break;
                const auto& r = b.rings[0];
                for (std::size_t i = 0; i < r.size() && !ok; ++i) {
                    const Eigen::Vector2d a = r[i], e = r[(i + 1) % r.size()] - a;
                    const double u = std::clamp((w.head<2>() - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
                    ok = (w.head<2>() - (a + u * e)).norm() < 0.08 && w.z() < b.top + 0.08;
                }
                // Roof: inside the (rectangular) footprint at roof height.
                if (!ok && std::abs(w.z() - b.top) < 0.08) {
                    bool inside = true;
                    for (std::size_t i = 0; i < r.size(); ++i) {
                        const Eigen::Vector2d e = r[(i + 1) % r.size()] - r[i], q = w.head<2>() - r[i];
                        inside = inside && e.x() * q.y() - e.y() * q.x() >= 0;
                    }
                    ok = inside;
                }
            }
            on += ok ? 1 : 0;
        }
        return double(on) / double(scan.size());
    };
    const double good = onModel(gt[25].T);
    EXPECT_GT(good, 0.85);  // the rest: kerbs, poles, signs, trees
    const double shifted = onModel(gt[25].T * poseFromXYZRPY(0.3, 0.0, 0.3, 0, 0, 0));
    EXPECT_LT(shifted, good - 0.3);
    // 1 Hz RTK/INS log: the same positions within its noise (5 sigma).
    const auto fixes = io::readGnssLog(d.file("s/gt_llh.csv"), io::parseGnssColumns("time=0,lat=1,lon=2,h=3"));
    ASSERT_EQ(fixes.size(), 3u);
    const io::Trajectory enu = io::gnssToEnu(fixes, io::Geodetic{c.origin_lat, c.origin_lon, c.origin_h});
    for (std::size_t i = 0; i < enu.size(); ++i) {
        const Eigen::Vector3d truth = sc.lidarPose(enu[i].t).translation();
        EXPECT_LT((enu[i].T.translation() - truth).head<2>().norm(), 5 * c.gnss_sd_horizontal * std::sqrt(2.0));
        EXPECT_LT(std::abs(enu[i].T.translation().z() - truth.z()), 5 * c.gnss_sd_vertical);
    }
    // Buildings read back through GDAL: same footprints, roofs within a centimetre.
    urban::BuildingReadOptions bo;
    bo.ground_field = "ground";
    const auto back = urban::readBuildings(d.file("s/buildings.geojson"), bo, io::Geodetic{c.origin_lat, c.origin_lon, c.origin_h});
    ASSERT_EQ(back.size(), sc.city.buildings.size());
    for (std::size_t i = 0; i < back.size(); i += 25) {
        EXPECT_NEAR(back[i].top - c.origin_h, sc.city.buildings[i].top, 0.01);
        EXPECT_LT((back[i].rings[0][0] - sc.city.buildings[i].rings[0][0]).norm(), 0.01);
    }
}

// A folder without scans replays them by ray casting, bit for bit the files' content.
TEST(Sim, ReplayedScansEqualTheWrittenOnes) {
    TempDir d;
    const sim::Scenario sc = sim::makeScenario(shortPreset("exp4-dense-dense", 0.3));
    sim::writeSimulation(sc, d.file("files"));
    sim::writeSimulation(sc, d.file("replay"), false);
    ASSERT_TRUE(sim::isReplayFolder(d.file("replay")));
    ASSERT_FALSE(sim::isReplayFolder(d.file("files")));
    const auto seq = sim::openReplay(d.file("replay"));
    ASSERT_EQ(seq->size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
        char name[32];
        std::snprintf(name, sizeof(name), "/velodyne/%06zu.bin", k);
        const PointCloud file = io::readPointCloud(d.file("files") + name);
        const PointCloud live = seq->load(k);
        ASSERT_EQ(file.size(), live.size());
        for (std::size_t i = 0; i < file.size(); i += 97) EXPECT_EQ(file.points[i], live.points[i]);
    }
}

// The traffic detector of the urban module against the simulator's true counts. Occluded
// vehicles (behind a bus, in a jam) are missed, so it under-counts dense traffic; the measured
// share is bounded here and reported in the README.
TEST(Sim, TrafficDetectorAgainstTrueCounts) {
    double share[2] = {0, 0}, detected_mean[2] = {0, 0};
    int i = 0;
    for (const std::string name : {"exp5-suburban-normal", "exp6-suburban-dense"}) {
        const sim::Scenario sc = sim::makeScenario(shortPreset(name, 3.0));
        const sim::LidarSimulator lidar(sc);
        double truth = 0, detected = 0, n = 0;
        for (int k = 0; k < sc.scans(); k += 3, ++n) {
            // The detector sees parked cars as vehicles too (the traffic count does not).
            truth += sc.vehiclesAround(sc.scanTime(k)) + sc.parkedAround(sc.scanTime(k));
            urban::TrafficConfig tc;
            tc.radius = sc.config.count_radius;
            detected += double(urban::detectVehicles(lidar.scan(k), tc).size());
        }
        share[i] = detected / truth;
        detected_mean[i++] = detected / n;
        std::printf("%s: true %.2f, detected %.2f vehicles per scan\n", name.c_str(), truth / n, detected / n);
    }
    EXPECT_GT(share[0], 0.8);   // measured 1.00
    EXPECT_LT(share[0], 1.25);
    EXPECT_GT(share[1], 0.55);  // measured 0.67 (0.44 without single faces): a jam hides vehicles behind others
    EXPECT_LT(share[1], 1.1);
    EXPECT_GT(detected_mean[1], detected_mean[0]);
}

// The odometry's altitude on a simulated drive (exp6, suburban hills, dense traffic, 20 s):
// NDT alone drifts nose-down and climbs; with the ground term (odometry/ground.hpp) z, roll and
// pitch follow the road. Errors at the last scan against the exact simulated pose.
TEST(Sim, GroundTermHoldsTheOdometrysAltitude) {
    TempDir d;
    const sim::Scenario sc = sim::makeScenario(shortPreset("exp6-suburban-dense", 20.0));
    sim::writeSimulation(sc, d.file("drive"), false);
    const auto seq = sim::openReplay(d.file("drive"));
    std::vector<PointCloud> scans;
    for (std::size_t k = 0; k < seq->size(); ++k) scans.push_back(seq->load(k));
    const Eigen::Isometry3d first = sc.lidarPose(sc.scanTime(0));
    auto run = [&](bool ground, double& dz, double& pitch_deg) {
        odometry::OdometryConfig c = odometry::OdometryConfig::forMode(odometry::Mode::Default);
        c.deskew_azimuth = -1;  // the simulated sensor spins clockwise
        c.ground.enabled = ground;
        odometry::Odometry odo(c);
        Eigen::Isometry3d last;
        for (std::size_t k = 0; k < scans.size(); ++k) last = odo.process(sc.scanTime(int(k)), scans[k]).T_world_sensor;
        const Eigen::Isometry3d truth = first.inverse() * sc.lidarPose(sc.scanTime(int(scans.size()) - 1));
        dz = last.translation().z() - truth.translation().z();
        pitch_deg = rad2deg(logSO3(truth.linear().transpose() * last.linear()).y());
    };
    double dz0, p0, dz1, p1;
    run(false, dz0, p0);
    run(true, dz1, p1);
    std::printf("altitude error after 20 s: NDT alone %+.3f m (pitch %+.3f deg), with ground %+.3f m (%+.3f deg)\n",
                dz0, p0, dz1, p1);
    // NDT alone is printed, not asserted: a more realistic simulator or a better matcher may
    // remove its drift, and that must not fail the test. The ground term's bound is the claim.
    EXPECT_LT(std::abs(dz1), 0.1);
    // The simulated lasers carry elevation residuals of 0.1 deg (1 sigma, as calibrated
    // sensors do), so the road's tilt in the scans is known to about that, not better.
    EXPECT_LT(std::abs(p1), 0.2);
}

// The creeping start (README): exp1 with seed 2 sets off at 0.5 m/s. Between scans of a flat
// road the laser rings lie at the same ranges, and with the map still the first scan alone,
// NDT holds the car at zero motion for good. Matched without the ground points while the map
// is one scan (GroundConfig::ndt_ground_band), the odometry follows. Position error after 6 s
// against the exact simulated pose.
TEST(Sim, CreepingStartFollowedWithoutTheGroundInNdt) {
    TempDir d;
    sim::ScenarioConfig cfg = shortPreset("exp1-sparse-normal", 6.0);
    cfg.seed = 2;
    const sim::Scenario sc = sim::makeScenario(cfg);
    sim::writeSimulation(sc, d.file("drive"), false);
    const auto seq = sim::openReplay(d.file("drive"));
    const Eigen::Isometry3d first = sc.lidarPose(sc.scanTime(0));
    const Eigen::Isometry3d truth = first.inverse() * sc.lidarPose(sc.scanTime(int(seq->size()) - 1));
    auto error = [&](double band) {
        odometry::OdometryConfig c = odometry::OdometryConfig::forMode(odometry::Mode::Default);
        c.deskew_azimuth = -1;
        c.ground.ndt_ground_band = band;
        odometry::Odometry odo(c);
        Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
        for (std::size_t k = 0; k < seq->size(); ++k) last = odo.process(seq->time(k), seq->load(k)).T_world_sensor;
        return (last.translation() - truth.translation()).norm();
    };
    const double with_ground = error(0.0), without = error(0.25);
    std::printf("after 6 s (%.1f m driven): error %.3f m with the ground in NDT, %.3f m without it at the start\n",
                truth.translation().norm(), with_ground, without);
    EXPECT_GT(truth.translation().norm(), 10.0);
    // The stall with the ground in NDT is printed, not asserted (a more realistic simulator may
    // remove it); default mode's band keeps the error small.
    EXPECT_LT(without, 0.3);
}

// A calibration error of the lasers' elevations moves every reported point by exactly that
// angle in elevation and nothing else; the rays, and so the ranges, stay those of the truth.
TEST(Sim, ElevationBiasTurnsEachPointByItsAngleOnly) {
    sim::ScenarioConfig c = shortPreset("exp5-suburban-normal", 0.2);
    const sim::Scenario truth = sim::makeScenario(c);
    c.lidar.elevation_bias_deg = -0.22;
    const sim::Scenario biased = sim::makeScenario(c);
    const PointCloud a = sim::LidarSimulator(truth).scan(1), b = sim::LidarSimulator(biased).scan(1);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 10000u);
    for (std::size_t i = 0; i < a.size(); i += 97) {
        const Eigen::Vector3d p = a.points[i].cast<double>(), q = b.points[i].cast<double>();
        EXPECT_NEAR(p.norm(), q.norm(), 1e-4);
        EXPECT_NEAR(std::atan2(p.y(), p.x()), std::atan2(q.y(), q.x()), 1e-5);
        const double ep = std::asin(p.z() / p.norm()), eq = std::asin(q.z() / q.norm());
        EXPECT_NEAR(rad2deg(eq - ep), -0.22, 1e-3) << i;
    }
}

// A mount tilted up towards the vehicle's front: the vehicle's forward axis lies that far below
// the sensor's horizontal plane.
TEST(Sim, MountPitchTiltsTheSensorAboutTheVehiclesLateralAxis) {
    sim::ScenarioConfig c = shortPreset("exp5-suburban-normal", 0.2);
    c.lidar.mount_pitch_deg = 1.5;
    const sim::Scenario sc = sim::makeScenario(c);
    const Eigen::Vector3d forward = sc.T_vehicle_lidar.linear().transpose() * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(rad2deg(std::asin(forward.z())), -1.5, 1e-9);
    EXPECT_NEAR(sc.T_vehicle_lidar.translation().z(), c.lidar.mount_height, 1e-12);
    // The lateral axis stays horizontal.
    EXPECT_NEAR((sc.T_vehicle_lidar.linear().transpose() * Eigen::Vector3d::UnitY()).z(), 0.0, 1e-12);
}

// The HDL-64E preset as KITTI mounts it: every point's elevation is one of the 64 lasers' (two
// blocks: every 1/3 deg from +2 to -8.33, every 1/2 deg from -8.83 to -24.33; the rays' own
// calibration residuals do not show in the reported angles), the mount is 1.73 m up, and
// scenario.json names the preset so that a replay casts the same sensor.
TEST(Sim, Hdl64ePresetCastsItsLasers) {
    sim::ScenarioConfig c = shortPreset("exp5-suburban-normal", 0.2);
    c.lidar = sim::lidarPreset("hdl64e");
    const sim::Scenario sc = sim::makeScenario(c);
    EXPECT_NEAR(sc.T_vehicle_lidar.translation().z(), 1.73, 1e-12);
    const PointCloud scan = sim::LidarSimulator(sc).scan(1);
    ASSERT_GT(scan.size(), 30000u);
    double lo = 90.0, hi = -90.0;
    for (std::size_t i = 0; i < scan.size(); i += 7) {
        const Eigen::Vector3d p = scan.points[i].cast<double>();
        const double e = rad2deg(std::asin(p.z() / p.norm()));
        lo = std::min(lo, e), hi = std::max(hi, e);
        // The laser index, a whole number in its block.
        const double k = e > -8.5 ? (2.0 - e) * 3.0 : (-8.83 - e) * 2.0;
        EXPECT_NEAR(k, std::round(k), 0.02) << i;
    }
    EXPECT_NEAR(lo, -24.33, 0.01);
    EXPECT_NEAR(hi, 2.0, 0.01);
    EXPECT_THROW(sim::lidarPreset("hdl128"), Error);
    TempDir d;
    sim::writeSimulation(sc, d.file("sim"), false, {});
    const sim::ScenarioConfig back = sim::readScenarioConfig(d.file("sim"));
    EXPECT_EQ(back.lidar.preset, "hdl64e");
    EXPECT_EQ(back.lidar.lasers, 64);
}
