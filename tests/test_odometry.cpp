// Odometry, the paper's uncertainty model and preprocessing against hand-derived values and
// KITTI ground truth.
#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <random>

#include "ndtslam/core/error.hpp"
#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/odometry/ground.hpp"
#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/uncertainty/paper_model.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

TEST(PaperUncertainty, Equations4To10) {
    ndt::RegistrationResult r;
    r.mean_residual_m = 0.3;  // eq 4
    r.iterations = 10;
    r.num_source_points = 20000;
    r.time_s = 0.05;
    uncertainty::PaperModelConfig c;
    c.C_t = 2.0, c.C_N = 0.01, c.C_p = 1.5, c.C_r = 0.1;
    c.machine_time = true;
    const auto u = uncertainty::paperUncertainty(r, c);
    EXPECT_DOUBLE_EQ(u.U_delta, 0.3);
    EXPECT_DOUBLE_EQ(u.U_t, 2.0 * 0.05);  // eq 5
    EXPECT_DOUBLE_EQ(u.U_N, 0.1);         // eq 6
    EXPECT_DOUBLE_EQ(u.U, 0.5);           // eq 7
    EXPECT_DOUBLE_EQ(u.information(0, 0), 1.0 / (2.25 * 0.5));  // eq 9
    EXPECT_DOUBLE_EQ(u.information(4, 4), 1.0 / (0.01 * 0.5));  // eq 10
    EXPECT_DOUBLE_EQ(u.information(0, 4), 0.0);                 // eq 8: block diagonal
    EXPECT_DOUBLE_EQ(u.reliability_m, 1.5 * std::sqrt(0.5));
    c.machine_time = false;  // 10 iterations x 20000 points x 1 us = 0.2 s
    EXPECT_DOUBLE_EQ(uncertainty::paperUncertainty(r, c).U_t, 2.0 * 0.2);
}

TEST(Preprocess, CropEgoBoxAndVoxel) {
    PointCloud c;
    c.points = {{0.5f, 0, 0},    // inside min range
                {2.0f, 0.5f, 0},  // inside the ego box (2.5 x 1.2 x 2.0 half extents)
                {3.0f, 0, 0},    // kept
                {0, 5.0f, 1.0f},  // kept
                {150, 0, 0}};    // beyond max range
    odometry::OdometryConfig cfg;
    cfg.voxel = 0.0;
    const PointCloud p = odometry::preprocess(c, cfg);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p.points[0], Eigen::Vector3f(3, 0, 0));
}

TEST(Preprocess, VerticalCorrectionLiftsElevation) {
    PointCloud c;
    c.points = {{10, 0, 0}, {0, -20, 0}};
    odometry::OdometryConfig cfg;
    cfg.voxel = 0.0;
    cfg.remove_ego = false;
    cfg.vertical_correction_deg = 0.5;
    const PointCloud p = odometry::preprocess(c, cfg);
    EXPECT_NEAR(p.points[0].z(), 10 * std::sin(deg2rad(0.5)), 1e-5);
    EXPECT_NEAR(p.points[1].z(), 20 * std::sin(deg2rad(0.5)), 1e-5);
    EXPECT_NEAR(p.points[1].norm(), 20.0, 1e-4);
}

TEST(Deskew, AzimuthTimesAndConstantVelocity) {
    // Motion of 1 m along x during the sweep; cw spin (sign -1): s = (1 - azimuth / pi) / 2.
    PointCloud c;
    c.points = {{10, 0, 0}, {0, 10, 0}, {0, -10, 0}};
    const Eigen::Isometry3d motion = poseFromXYZRPY(1.0, 0, 0, 0, 0, 0);
    const PointCloud d = odometry::deskew(c, motion, -1);
    EXPECT_NEAR(d.points[0].x(), 10.0, 1e-6);         // azimuth 0: mid-sweep, unchanged
    EXPECT_NEAR(d.points[1].x(), -0.25, 1e-6);        // +90 deg: s = 0.25
    EXPECT_NEAR(d.points[2].x(), 0.25, 1e-6);         // -90 deg: s = 0.75
}

namespace {
struct OdoRun {
    double ate = 0.0, max = 0.0;
};
OdoRun runKitti(odometry::Mode mode, bool kitti_corrections) {
    const std::string dir = dataPath("kitti00/seq");
    auto seq = io::openSequence(dir);
    auto cfg = odometry::OdometryConfig::forMode(mode);
    if (kitti_corrections) {
        cfg.vertical_correction_deg = 0.22;
        cfg.deskew_azimuth = -1;
    }
    odometry::Odometry odo(cfg);
    io::Trajectory est;
    for (std::size_t i = 0; i < seq->size(); ++i) {
        const auto s = odo.process(seq->time(i), seq->load(i));
        est.push_back({s.t, s.T_world_sensor});
    }
    const io::Trajectory gt = io::readKittiPoses(dir + "/poses.txt", dir + "/calib.txt", dir + "/times.txt");
    eval::EvalConfig ec;
    ec.alignment = eval::Alignment::None;
    const auto r = eval::evaluate(est, gt, ec);
    return {r.ate_rmse_m, r.error_3d.max};
}
}  // namespace

TEST(Odometry, KittiFramesAgainstGroundTruth) {
    // KITTI 00 frames 0-30 (26 m). Measured here: default 1.11 m ATE (0.98 with the KITTI
    // corrections: 0.22 deg vertical angle, cw deskew), paper 1.10 (1.09); most of it is the
    // first 15 steps, which every NDT variant (and PCL) under-estimates by 5-18 cm each
    // (0.68 m for 0 -> 1 where the ground truth says 0.86).
    const OdoRun def = runKitti(odometry::Mode::Default, false);
    const OdoRun pap = runKitti(odometry::Mode::Paper, false);
    const OdoRun def_k = runKitti(odometry::Mode::Default, true);
    const OdoRun pap_k = runKitti(odometry::Mode::Paper, true);
    EXPECT_LT(def.ate, 1.2);
    EXPECT_LT(pap.ate, 1.2);
    EXPECT_LT(def_k.ate, 1.03);
    EXPECT_LT(def_k.ate, pap_k.ate);  // default no worse than paper (with KITTI corrections)
    EXPECT_LT(def_k.max, 1.22);
}

TEST(Odometry, StationaryVehicleDoesNotDrift) {
    // One real scan repeated 20 times with 1 cm noise.
    const PointCloud base = io::readPointCloud(dataPath("kitti00/000050.bin"));
    std::mt19937 rng(5);
    std::normal_distribution<float> n(0.0f, 0.01f);
    for (auto mode : {odometry::Mode::Default, odometry::Mode::Paper}) {
        odometry::Odometry odo(odometry::OdometryConfig::forMode(mode));
        Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
        for (int k = 0; k < 20; ++k) {
            PointCloud c = base;
            for (auto& p : c.points) p += Eigen::Vector3f(n(rng), n(rng), n(rng));
            last = odo.process(0.1 * k, c).T_world_sensor;
        }
        // Default mode matches against its map and stays put. The paper's scan-to-scan chain
        // with PCL's epsilon 0.01 random-walks (measured: 7 cm / 0.22 deg after 20 scans);
        // bounded loosely so that a regression shows.
        const bool def = mode == odometry::Mode::Default;
        EXPECT_LT(last.translation().norm(), def ? 0.02 : 0.15) << odometry::toString(mode);
        EXPECT_LT(rad2deg(rotationError(last, Eigen::Isometry3d::Identity())), def ? 0.05 : 0.5);
    }
}

TEST(Sequence, KittiLayoutAndTimes) {
    auto seq = io::openSequence(dataPath("kitti00/seq"));
    EXPECT_EQ(seq->size(), 31u);
    EXPECT_TRUE(seq->warnings.empty());
    EXPECT_GT(seq->time(30), seq->time(29));
    TempDir tmp;  // a bare folder with numbered scans: 10 Hz with a warning
    for (int i = 0; i < 3; ++i) {
        const std::string name = tmp.file("00000" + std::to_string(i) + ".bin");
        std::ifstream in(dataPath("kitti00/000050.bin"), std::ios::binary);
        std::ofstream out(name, std::ios::binary);
        out << in.rdbuf();
    }
    auto bare = io::openSequence(tmp.path);
    EXPECT_EQ(bare->size(), 3u);
    EXPECT_EQ(bare->warnings.size(), 1u);
    EXPECT_DOUBLE_EQ(bare->time(2), 0.2);
    EXPECT_THROW(io::openSequence(tmp.file("nope")), Error);
}

TEST(Odometry, KeyframeRateStepsOfUpToTwelveMetres) {
    // The five KITTI 07 keyframes, 3-12 m and up to ~45 deg apart, as a sequence: the first
    // step has no motion estimate and the later ones break constant velocity, so this needs
    // the wide coarse-to-fine basin. Each relative pose within 5 cm / 0.3 deg of graph.txt's.
    const std::vector<Eigen::Isometry3d> ref = kitti07Poses();
    ASSERT_EQ(ref.size(), 5u);
    odometry::Odometry odo(odometry::OdometryConfig::forMode(odometry::Mode::Default));
    std::vector<Eigen::Isometry3d> est;
    for (int i = 0; i < 5; ++i) {
        const PointCloud c = io::readPointCloud(dataPath("kitti07_keyframes/00000" + std::to_string(i) + "/points.bin"));
        est.push_back(odo.process(0.5 * i, c).T_world_sensor);
    }
    for (int i = 1; i < 5; ++i) {
        const Eigen::Isometry3d d_ref = ref[std::size_t(i - 1)].inverse() * ref[std::size_t(i)];
        const Eigen::Isometry3d d_est = est[std::size_t(i - 1)].inverse() * est[std::size_t(i)];
        EXPECT_LT(translationError(d_est, d_ref), 0.05) << i;
        EXPECT_LT(rad2deg(rotationError(d_est, d_ref)), 0.3) << i;
    }
}

TEST(Odometry, ScansPreparedAheadOnAnotherThreadGiveTheSamePoses) {
    // `ndtslam run` with 2+ threads reads and preprocesses the next scan while this one is
    // matched: the poses must be those of the plain in-order run, bit for bit, as with 2 NDT
    // threads.
    auto seq = io::openSequence(dataPath("kitti00/seq"));
    auto cfg = odometry::OdometryConfig::forMode(odometry::Mode::Default);
    cfg.deskew_azimuth = -1;  // deskew needs the motion estimate: it must stay in process()
    odometry::Odometry plain(cfg), ahead(cfg);
    auto cfg2 = cfg;
    cfg2.ndt.num_threads = 2;  // and the local map's k-d tree built in the background
    odometry::Odometry two(cfg2);
    std::future<odometry::PreparedScan> next =
        std::async(std::launch::async, [&] { return ahead.prepare(seq->load(0)); });
    for (std::size_t i = 0; i < seq->size(); ++i) {
        const PointCloud scan = seq->load(i);
        const odometry::PreparedScan p = next.get();
        if (i + 1 < seq->size())
            next = std::async(std::launch::async, [&, i] { return ahead.prepare(seq->load(i + 1)); });
        const auto a = plain.process(seq->time(i), scan);
        const auto b = ahead.process(seq->time(i), scan, &p);
        ASSERT_TRUE(p.preprocessed);
        EXPECT_EQ(a.points, b.points) << i;
        EXPECT_TRUE(a.T_world_sensor.matrix() == b.T_world_sensor.matrix()) << i;
        EXPECT_TRUE(a.plane_hessian == b.plane_hessian) << i;
        const auto c = two.process(seq->time(i), scan);
        EXPECT_TRUE(a.T_world_sensor.matrix() == c.T_world_sensor.matrix()) << i;
        EXPECT_EQ(a.uncertainty.U, c.uncertainty.U) << i;
    }
}

TEST(Odometry, OldKeyframesAreArchivedCompactAndPaperModeKeepsEveryTwoMetres) {
    const std::string dir = dataPath("kitti00/seq");
    auto seq = io::openSequence(dir);
    for (auto mode : {odometry::Mode::Default, odometry::Mode::Paper}) {
        auto cfg = odometry::OdometryConfig::forMode(mode);
        cfg.local_map_keyframes = 4;  // 26 m of drive: 11 keyframes
        odometry::Odometry odo(cfg);
        odo.setArchiveFolder(::testing::TempDir());
        std::vector<PointCloud> pre;  // what each keyframe was
        for (std::size_t i = 0; i < seq->size(); ++i) {
            const PointCloud scan = seq->load(i);
            const auto s = odo.process(seq->time(i), scan);
            if (s.keyframe) pre.push_back(odometry::preprocess(scan, cfg));
        }
        ASSERT_EQ(odo.numKeyframes(), pre.size());
        EXPECT_THROW(odo.setArchiveFolder(::testing::TempDir()), Error);  // too late
        const std::size_t window = mode == odometry::Mode::Default ? std::size_t(cfg.local_map_keyframes) : 1;
        ASSERT_GT(pre.size(), window + 3);
        Eigen::Isometry3d last_kept;
        bool any = false;
        std::size_t kept = 0;
        for (std::size_t k = 0; k < pre.size(); ++k) {
            if (!odo.hasKeyframeCloud(k)) {
                EXPECT_EQ(mode, odometry::Mode::Paper) << k;
                EXPECT_TRUE(odo.keyframeCloud(k).empty());
                continue;
            }
            ++kept;
            const PointCloud c = odo.keyframeCloud(k);
            ASSERT_EQ(c.size(), pre[k].size()) << k;
            double err = 0.0;
            for (std::size_t i = 0; i < c.size(); ++i)
                err = std::max(err, double((c.points[i] - pre[k].points[i]).norm()));
            // Archived: 100 m range / 32767 per axis, half of it rounding; recent ones exact.
            if (k + window < pre.size()) {
                EXPECT_LT(err, 0.003) << k;
            } else {
                EXPECT_EQ(err, 0.0) << k;
            }
            if (mode == odometry::Mode::Paper && any && k + window < pre.size()) {
                EXPECT_GE((last_kept.inverse() * odo.keyframePose(k)).translation().norm(), cfg.keyframe_distance - 1e-9) << k;
            }
            last_kept = odo.keyframePose(k);
            any = true;
        }
        if (mode == odometry::Mode::Paper) {
            EXPECT_LT(kept, pre.size() / 2);  // ~0.8 m a scan: about every third
        } else {
            EXPECT_EQ(kept, pre.size());
        }
    }
}

namespace {
// A road z = 0.05 x - 0.02 y + 1 sampled every 0.25 m over [-30, 30]^2, plus a 3 m wall along
// x = 12 and a 0.15 m kerb step at y > 7 (the pavement), in the world frame.
std::vector<Eigen::Vector3f> slopedRoad() {
    std::vector<Eigen::Vector3f> pts;
    auto road = [](double x, double y) { return 0.05 * x - 0.02 * y + 1.0 + (y > 7.0 ? 0.15 : 0.0); };
    for (double x = -30; x <= 30; x += 0.25)
        for (double y = -30; y <= 30; y += 0.25) pts.emplace_back(float(x), float(y), float(road(x, y)));
    for (double y = -30; y <= 30; y += 0.25)
        for (double z = 0; z <= 3; z += 0.25) pts.emplace_back(12.1f, float(y), float(road(12.1, y) + z));
    return pts;
}
}  // namespace

TEST(Ground, ColumnPlanesOfASlopedRoadNotOfTheKerbOrWall) {
    odometry::GroundConfig cfg;
    const odometry::GroundMap g(slopedRoad(), cfg);
    const Eigen::Vector3d n_true = Eigen::Vector3d(-0.05, 0.02, 1.0).normalized();
    Eigen::Vector3d n;
    double d = 0.0;
    int checked = 0;
    for (double x : {-21.0, -5.0, 3.0, 25.0})
        for (double y : {-20.0, -3.0, 13.0}) {
            ASSERT_TRUE(g.plane(x, y, n, d)) << x << " " << y;
            const double z = 0.05 * x - 0.02 * y + 1.0 + (y > 7.0 ? 0.15 : 0.0);
            EXPECT_LT((n - n_true).norm(), 1e-4);
            EXPECT_NEAR(n.dot(Eigen::Vector3d(x, y, z)), d, 1e-4);
            ++checked;
        }
    EXPECT_EQ(checked, 12);
    // The column holding the kerb (y in [6, 8)) mixes road and pavement (3 rows in 8 raised): no plane.
    EXPECT_FALSE(g.plane(3.0, 7.0, n, d));
    // The wall's foot is in its columns' lowest band: no plane there either.
    EXPECT_FALSE(g.plane(12.5, -3.0, n, d));
    EXPECT_FALSE(g.plane(40.0, 0.0, n, d));  // outside the map
}

TEST(Ground, WithoutGroundDropsTheRoadKeepsTheWallAndTheCar) {
    std::vector<Eigen::Vector3f> pts = slopedRoad();
    // A car body (0.3-1.5 m above the road, 4.5 x 1.8 m) standing on it.
    std::size_t car = 0;
    for (double x = -10.0; x <= -5.5; x += 0.25)
        for (double z = 0.3; z <= 1.5; z += 0.2, car += 2) {
            const float road = float(0.05 * x - 0.02 * 2.0 + 1.0);
            pts.emplace_back(float(x), 2.0f, road + float(z));
            pts.emplace_back(float(x), 3.8f, road + float(z));
        }
    PointCloud scan;
    for (const auto& p : pts) scan.points.push_back(p);
    const PointCloud out = odometry::withoutGround(scan, 2.0, 0.25);
    // Kept: the wall from 0.25 m up (12 of its 13 rows: its column's lowest point is road
    // 5-45 mm below the wall's foot) and the whole car.
    // A 2 m column of this road spans 0.14 m (slope 0.05 and 0.02), the kerb 0.15 m: all road.
    std::size_t wall = 0, body = 0, other = 0;
    for (const auto& p : out.points) {
        if (std::abs(p.x() - 12.1f) < 1e-4f) ++wall;
        else if (p.x() <= -5.5f + 1e-4f && p.x() >= -10.0f - 1e-4f && (std::abs(p.y() - 2.0f) < 1e-4f || std::abs(p.y() - 3.8f) < 1e-4f) &&
                 p.z() > float(0.05 * p.x() - 0.04 + 1.0) + 0.29f) ++body;
        else ++other;
    }
    EXPECT_EQ(other, 0u);
    EXPECT_EQ(body, car);
    EXPECT_EQ(wall, 241u * 12u);
}

TEST(Ground, RefineRecoversHeightRollPitchAndKeepsXYYaw) {
    odometry::GroundConfig cfg;
    const odometry::GroundMap g(slopedRoad(), cfg);
    // A sensor 1.8 m above the road at (2, -4), tilted with the road, sees the road points of a
    // 25 m disc (sensor frame).
    const Eigen::Isometry3d truth = poseFromXYZRPY(2.0, -4.0, 0.05 * 2 + 0.02 * 4 + 1.0 + 1.8, deg2rad(-1.1),
                                                   deg2rad(-2.9), deg2rad(30.0));
    PointCloud scan;
    for (const Eigen::Vector3f& p : slopedRoad())
        if ((p.head<2>() - Eigen::Vector2f(2, -4)).norm() < 25.0 && std::abs(p.x() - 12.1f) > 0.01f)
            scan.points.push_back((truth.inverse() * p.cast<double>()).cast<float>());
    // Start 20 cm high with 1.5 deg of roll and 0.9 deg of pitch wrong.
    const Eigen::Isometry3d start = poseFromXYZRPY(2.0, -4.0, truth.translation().z() + 0.2, deg2rad(0.4),
                                                   deg2rad(-2.0), deg2rad(30.0));
    const odometry::GroundFit f = odometry::refineOnGround(g, scan, start, cfg);
    ASSERT_TRUE(f.applied);
    EXPECT_GT(f.matches, 1000);
    EXPECT_LT(f.rms, 1e-3);
    // Roll and pitch are updated about the sensor's own axes, so the truth is reached to second
    // order only (yaw moves by their product, ~0.02 deg here).
    EXPECT_LT(std::abs(f.T_world_sensor.translation().z() - truth.translation().z()), 1e-3);
    EXPECT_LT(rad2deg(rotationError(f.T_world_sensor, truth)), 0.03);
    EXPECT_DOUBLE_EQ(f.T_world_sensor.translation().x(), 2.0);
    EXPECT_DOUBLE_EQ(f.T_world_sensor.translation().y(), -4.0);
    // x, y and yaw are NDT's: off by 3 cm / 0.2 deg they stay so, and the road under the
    // shifted points sets z and the tilt (here 1.1 mm higher: 0.05 * 0.03 - 0.02 * 0.02).
    const Eigen::Isometry3d off = poseFromXYZRPY(2.03, -3.98, truth.translation().z(), deg2rad(-1.1),
                                                 deg2rad(-2.9), deg2rad(30.2));
    const odometry::GroundFit fo = odometry::refineOnGround(g, scan, off, cfg);
    ASSERT_TRUE(fo.applied);
    EXPECT_DOUBLE_EQ(fo.T_world_sensor.translation().x(), 2.03);
    EXPECT_DOUBLE_EQ(fo.T_world_sensor.translation().y(), -3.98);
    EXPECT_NEAR(rad2deg(rpyFromRotation(fo.T_world_sensor.linear()).z()), 30.2, 0.01);
    EXPECT_NEAR(fo.T_world_sensor.translation().z() - truth.translation().z(), 0.05 * 0.03 - 0.02 * 0.02, 5e-4);
    // Without ground under the scan (a map elsewhere) nothing changes.
    const odometry::GroundMap far(std::vector<Eigen::Vector3f>{{100, 100, 0}, {101, 100, 0}}, cfg);
    const odometry::GroundFit none = odometry::refineOnGround(far, scan, start, cfg);
    EXPECT_FALSE(none.applied);
    EXPECT_TRUE(none.T_world_sensor.isApprox(start));
}
