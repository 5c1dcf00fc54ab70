// Error analysis against hand-derived values (paper section 4, KITTI devkit metric).
#include <cmath>
#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {
// Straight drive east at 1 m/s, 10 Hz, 0..duration s.
io::Trajectory straightEast(double duration, double heading = 0.0) {
    io::Trajectory t;
    for (int i = 0; i <= int(duration * 10 + 0.5); ++i) {
        io::StampedPose p;
        p.t = 0.1 * i;
        p.T = poseFromXYZRPY(p.t * std::cos(heading), p.t * std::sin(heading), 0, 0, 0, heading);
        t.push_back(p);
    }
    return t;
}
}  // namespace

TEST(Eval, ShiftedEstimateGivesHandDerivedComponents) {
    // Heading 30 deg; estimate 1 m to the left, 2 m ahead, 0.5 m up of the truth.
    const double h = deg2rad(30.0);
    const io::Trajectory gt = straightEast(100.0, h);
    io::Trajectory est = gt;
    const Eigen::Vector3d fwd(std::cos(h), std::sin(h), 0), left(-std::sin(h), std::cos(h), 0);
    for (auto& p : est) p.T.translation() += 2.0 * fwd + 1.0 * left + Eigen::Vector3d(0, 0, 0.5);
    eval::EvalConfig cfg;
    cfg.alignment = eval::Alignment::None;
    const eval::EvalResult r = eval::evaluate(est, gt, cfg);
    EXPECT_EQ(r.epochs.size(), gt.size());
    EXPECT_NEAR(r.lateral.mean, 1.0, 1e-9);
    EXPECT_NEAR(r.epochs[5].lateral, 1.0, 1e-9);  // signed: left is positive
    EXPECT_NEAR(r.longitudinal.mean, 2.0, 1e-9);
    EXPECT_NEAR(r.altitude.mean, 0.5, 1e-9);
    EXPECT_NEAR(r.horizontal.mean, std::sqrt(5.0), 1e-9);
    EXPECT_NEAR(r.error_3d.mean, std::sqrt(5.25), 1e-9);
    EXPECT_NEAR(r.paper_2d.mean, 3.0, 1e-9);
    EXPECT_NEAR(r.paper_3d.mean, 3.5, 1e-9);
    EXPECT_NEAR(r.duration_s, 100.0, 1e-9);
    EXPECT_NEAR(r.gradient_3d, std::sqrt(5.25) / 100.0, 1e-12);
    EXPECT_NEAR(r.paper_gradient_2d, 3.0 / 100.0, 1e-12);
    EXPECT_NEAR(r.error_3d.std, 0.0, 1e-9);
    EXPECT_NEAR(r.ate_rmse_m, std::sqrt(5.25), 1e-9);
    EXPECT_NEAR(r.rpe_trans_rmse_m, 0.0, 1e-9);  // a constant offset has no relative error
}

TEST(Eval, RelativePoseErrorOfAStretchedTrack) {
    // Each 0.1 s step of the estimate is 1 cm longer than the truth's: RPE 1 cm, 0 deg.
    const io::Trajectory gt = straightEast(10.0);
    io::Trajectory est = gt;
    for (std::size_t i = 0; i < est.size(); ++i) est[i].T.translation().x() *= 1.1;
    eval::EvalConfig cfg;
    cfg.alignment = eval::Alignment::None;
    const eval::EvalResult r = eval::evaluate(est, gt, cfg);
    EXPECT_NEAR(r.rpe_trans_rmse_m, 0.01, 1e-9);
    EXPECT_NEAR(r.rpe_rot_rmse_deg, 0.0, 1e-9);
    // Per epoch (errors.csv's rpe_trans_m, rpe_rot_deg): 0 at the first, 1 cm at each other.
    EXPECT_EQ(r.epochs[0].rpe_trans, 0.0);
    for (std::size_t i = 1; i < r.epochs.size(); ++i) EXPECT_NEAR(r.epochs[i].rpe_trans, 0.01, 1e-9) << i;
    // Each step of the estimate also turned 0.5 deg about z more than the truth's.
    for (std::size_t i = 0; i < est.size(); ++i)
        est[i].T.linear() = Eigen::AngleAxisd(deg2rad(0.5 * double(i)), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const eval::EvalResult t = eval::evaluate(est, gt, cfg);
    for (std::size_t i = 1; i < t.epochs.size(); ++i) EXPECT_NEAR(t.epochs[i].rpe_rot, deg2rad(0.5), 1e-9) << i;
}

TEST(Eval, InitialAlignmentRemovesStartPoseAndHeadingOnly) {
    // Estimate in its own frame: rotated by 40 deg and offset; a pure rigid copy aligns to 0.
    const io::Trajectory gt = straightEast(50.0, deg2rad(10.0));
    io::Trajectory est = gt;
    const Eigen::Isometry3d W = poseFromXYZRPY(5, -3, 1, 0, 0, deg2rad(40.0));
    for (auto& p : est) p.T = W * p.T;
    const eval::EvalResult r = eval::evaluate(est, gt, {});
    EXPECT_LT(r.error_3d.max, 1e-6);
    // SE3 (Umeyama) too.
    eval::EvalConfig se3;
    se3.alignment = eval::Alignment::SE3;
    EXPECT_LT(eval::evaluate(est, gt, se3).error_3d.max, 1e-6);
}

TEST(Eval, AssociationInterpolatesAtGroundTruthEpochs) {
    // GT at 1 Hz (as the paper's RTK/INS), estimate at 10 Hz, offset 0.05 s: linear
    // interpolation of a straight constant-speed drive is exact.
    io::Trajectory gt;
    for (const auto& p : straightEast(20.0))
        if (std::abs(p.t - std::round(p.t)) < 1e-9) gt.push_back(p);
    io::Trajectory est = straightEast(20.0);
    for (auto& p : est) {
        p.t += 0.05;
        p.T.translation().x() += 0.05;
    }
    eval::EvalConfig cfg;
    cfg.alignment = eval::Alignment::None;
    const eval::EvalResult r = eval::evaluate(est, gt, cfg);
    EXPECT_EQ(r.epochs.size(), 20u);  // t = 1..20 (t = 0 precedes the estimate)
    EXPECT_LT(r.error_3d.max, 1e-9);
}

TEST(Eval, NoOverlapIsAnError) {
    io::Trajectory gt = straightEast(10.0), est = straightEast(10.0);
    for (auto& p : est) p.t += 100.0;
    try {
        eval::evaluate(est, gt, {});
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("do not overlap"), std::string::npos);
    }
}

TEST(Eval, KittiMetricOfOnePercentScaleDrift) {
    std::vector<Eigen::Isometry3d> gt, est;
    for (int i = 0; i <= 1000; ++i) {  // 1 m steps along x, 1000 m
        gt.push_back(poseFromXYZRPY(i, 0, 0, 0, 0, 0));
        est.push_back(poseFromXYZRPY(1.01 * i, 0, 0, 0, 0, 0));
    }
    const auto k = eval::kittiMetric(gt, est);
    ASSERT_TRUE(k.has_value());
    EXPECT_NEAR(k->t_err_pct, 1.0, 0.02);  // segment ends snap to the next 1 m pose
    EXPECT_NEAR(k->r_err_deg_per_100m, 0.0, 1e-9);
    std::vector<Eigen::Isometry3d> short_gt(gt.begin(), gt.begin() + 50);
    EXPECT_FALSE(eval::kittiMetric(short_gt, short_gt).has_value());  // < 100 m
}

TEST(Eval, PaperConventionsReproduceThePublishedTables) {
    // Tables 2-7 through our evaluation: an estimate off the truth by each table's mean lateral,
    // longitudinal and altitude errors over its duration must give the table's "2D" (lateral +
    // longitudinal), "3D" (2D + altitude) and gradients (mean / duration), within their rounding.
    std::ifstream f(dataPath("paper/published_tables.csv"));
    std::string line;
    std::getline(f, line);
    int rows = 0;
    while (std::getline(f, line)) {
        const std::vector<std::string> c = splitCsv(line);
        if (c.size() < 14 || c[5] != "mean") continue;
        const double dur = std::stod(c[3]), lat = std::stod(c[6]), lon = std::stod(c[7]),
                     alt = std::stod(c[8]), p2 = std::stod(c[10]), g2 = std::stod(c[11]),
                     p3 = std::stod(c[12]), g3 = std::stod(c[13]);
        const double h = deg2rad(40.0);
        const io::Trajectory gt = straightEast(dur, h);
        io::Trajectory est = gt;
        const Eigen::Vector3d fwd(std::cos(h), std::sin(h), 0), left(-std::sin(h), std::cos(h), 0);
        for (auto& p : est) p.T.translation() += lon * fwd + lat * left + Eigen::Vector3d(0, 0, alt);
        eval::EvalConfig cfg;
        cfg.alignment = eval::Alignment::None;
        const eval::EvalResult r = eval::evaluate(est, gt, cfg);
        // Each published number is rounded to 0.01 m: 2D sums two rounded terms and is rounded
        // itself (0.015 m at most), 3D three (0.02 m).
        EXPECT_NEAR(r.paper_2d.mean, p2, 0.0151) << c[0];
        // Durations are "about N s": 2 % tolerance on the gradients.
        EXPECT_NEAR(r.paper_gradient_2d, g2, 0.02 * g2 + 0.0005) << c[0];
        // Tables 4-5 (exp3, exp4) publish the Euclidean eq-15 error of varying errors as "3D",
        // the others the sum (tests/data/paper/README.md): ours is the sum, and the Euclidean
        // error of constant errors is the norm of the means, below the published value.
        if (c[0] != "exp3" && c[0] != "exp4") {
            EXPECT_NEAR(r.paper_3d.mean, p3, 0.0201) << c[0];
            EXPECT_NEAR(r.paper_gradient_3d, g3, 0.02 * g3 + 0.0005) << c[0];
        } else {
            EXPECT_NEAR(r.error_3d.mean, std::sqrt(lat * lat + lon * lon + alt * alt), 1e-9) << c[0];
            EXPECT_LT(r.error_3d.mean, p3) << c[0];
        }
        ++rows;
    }
    EXPECT_EQ(rows, 6);
}

TEST(TrajectoryIO, TumRoundTripAndErrorsWithLineNumbers) {
    TempDir tmp;
    io::Trajectory t = straightEast(1.0, 0.3);
    io::writeTum(tmp.file("a.tum"), t);
    const io::Trajectory back = io::readTum(tmp.file("a.tum"));
    ASSERT_EQ(back.size(), t.size());
    EXPECT_LT(translationError(back[7].T, t[7].T), 1e-8);
    EXPECT_LT(rotationError(back[7].T, t[7].T), 1e-8);
    writeFile(tmp.file("bad.tum"), "# header\n0 0 0 0 0 0 0 1\n0.1 0 0 x 0 0 0 1\n");
    try {
        io::readTum(tmp.file("bad.tum"));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("bad.tum:3"), std::string::npos) << e.what();
    }
    writeFile(tmp.file("back.tum"), "0 0 0 0 0 0 0 1\n0.2 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1\n");
    EXPECT_THROW(io::readTum(tmp.file("back.tum")), Error);
}

TEST(TrajectoryIO, KittiPosesInLidarFrame) {
    // KITTI 00 ground truth: moved into the LiDAR frame the car drives along +x (forward).
    const io::Trajectory t =
        io::readKittiPoses(dataPath("kitti00/poses.txt"), dataPath("kitti00/calib.txt"));
    ASSERT_EQ(t.size(), 101u);
    EXPECT_NEAR(t[10].t, 1.0, 1e-12);
    const Eigen::Vector3d d = t[1].T.translation() - t[0].T.translation();
    EXPECT_GT(d.x(), 0.5);  // about 0.86 m forward
    EXPECT_LT(std::abs(d.z()), 0.1);
}

#include "ndtslam/io/gnss_io.hpp"

namespace {
// WGS84 radii of curvature (hand-derived check, independent of GeographicLib).
constexpr double kA = 6378137.0, kF = 1.0 / 298.257223563;
double meridianRadius(double lat) {
    const double e2 = kF * (2 - kF), s = std::sin(lat);
    return kA * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
}
double normalRadius(double lat) {
    const double e2 = kF * (2 - kF), s = std::sin(lat);
    return kA / std::sqrt(1 - e2 * s * s);
}
}  // namespace

TEST(Gnss, PointsHundredMetresNorthAndEastOfTheOrigin) {
    const double lat0 = 22.3, lon0 = 114.17, h0 = 10.0;  // Hong Kong (Tsim Sha Tsui)
    const double phi = deg2rad(lat0);
    const double dlat = rad2deg(100.0 / meridianRadius(phi));
    const double dlon = rad2deg(100.0 / (normalRadius(phi) * std::cos(phi)));
    TempDir tmp;
    std::ostringstream csv;
    csv << std::setprecision(12) << "time,lat,lon,h\n"
        << "0," << lat0 << "," << lon0 << "," << h0 << "\n"
        << "1," << lat0 + dlat << "," << lon0 << "," << h0 << "\n"
        << "2," << lat0 << "," << lon0 + dlon << "," << h0 + 5 << "\n";
    writeFile(tmp.file("g.csv"), csv.str());
    const auto fixes = io::readGnssLog(tmp.file("g.csv"), io::parseGnssColumns("time=0,lat=1,lon=2,h=3"));
    ASSERT_EQ(fixes.size(), 3u);
    const io::Trajectory t = io::gnssToEnu(fixes, std::nullopt);
    EXPECT_NEAR(t[1].T.translation().x(), 0.0, 1e-3);
    EXPECT_NEAR(t[1].T.translation().y(), 100.0, 1e-2);
    EXPECT_NEAR(t[1].T.translation().z(), -100.0 * 100.0 / (2 * meridianRadius(phi)), 1e-3);
    EXPECT_NEAR(t[2].T.translation().x(), 100.0, 1e-2);
    EXPECT_NEAR(t[2].T.translation().y(), 0.0, 1e-2);
    EXPECT_NEAR(t[2].T.translation().z(), 5.0 - 100.0 * 100.0 / (2 * normalRadius(phi)), 1e-3);
}

TEST(Gnss, DegreesMinutesSecondsAndHeaders) {
    TempDir tmp;
    // 22 deg 18' 00" N = 22.3, 114 deg 10' 12" E = 114.17; sign on the degrees.
    writeFile(tmp.file("d.txt"), "GPS log\nt d m s d m s h\n5 22 18 0 114 10 12 3\n6 -22 18 0 -114 10 12 3\n");
    const auto f = io::readGnssLog(tmp.file("d.txt"), io::parseGnssColumns("time=0,lat=1-3,lon=4-6,h=7"));
    ASSERT_EQ(f.size(), 2u);
    EXPECT_NEAR(f[0].lat, 22.3, 1e-12);
    EXPECT_NEAR(f[0].lon, 114.17, 1e-12);
    EXPECT_NEAR(f[1].lat, -22.3, 1e-12);
    // SPAN-style attitude and its std-devs.
    writeFile(tmp.file("s.txt"), "1 22.3 114.17 5 0.5 -0.2 270 0.01 0.02 0.03 0.1\n");
    const auto s = io::readGnssLog(tmp.file("s.txt"), io::parseGnssColumns(
        "time=0,lat=1,lon=2,h=3,roll=4,pitch=5,heading=6,sd_e=7,sd_n=8,sd_u=9,heading_sd=10"));
    ASSERT_EQ(s.size(), 1u);
    EXPECT_DOUBLE_EQ(*s[0].heading, 270.0);
    EXPECT_DOUBLE_EQ(*s[0].sd_u, 0.03);
    EXPECT_DOUBLE_EQ(*s[0].heading_sd, 0.1);
    // Heading 270 (west, clockwise from north) is ENU yaw 180 deg.
    const io::Trajectory st = io::gnssToEnu(s, std::nullopt);
    EXPECT_NEAR((st[0].T.linear() * Eigen::Vector3d::UnitX()).x(), -1.0, 1e-2);
    EXPECT_THROW(io::parseGnssColumns("time=0,lat=1"), Error);
    EXPECT_THROW(io::parseGnssColumns("time=0,lat=1,lon=2,h=3,speed=4"), Error);
    EXPECT_THROW(io::parseGnssColumns("time=0,lat=1-2,lon=3,h=4"), Error);
    writeFile(tmp.file("e.txt"), "t lat lon h\n1 22 114 3\nbroken line\n");
    try {
        io::readGnssLog(tmp.file("e.txt"), io::parseGnssColumns("time=0,lat=1,lon=2,h=3"));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("e.txt:3"), std::string::npos) << e.what();
    }
}

TEST(Gnss, RealOxtsLogLoadsWithItsHeader) {
    // 467 OXTS RT3003 fixes in Karlsruhe: "Time Latitude Longitude Altitude PositionSigma".
    const auto f = io::readGnssLog(dataPath("gnss/kitti_raw_gps.txt"), io::parseGnssColumns("time=0,lat=1,lon=2,h=3"));
    EXPECT_EQ(f.size(), 467u);
    const io::Trajectory t = io::gnssToEnu(f, std::nullopt);
    EXPECT_LT(t.front().T.translation().norm(), 1e-9);  // origin = first fix
    // Second fix 2 s later: about 12 m north, 7 m east (hand: dlat*M, dlon*N*cos(lat)).
    const double phi = deg2rad(f[0].lat);
    EXPECT_NEAR(t[1].T.translation().y(), deg2rad(f[1].lat - f[0].lat) * meridianRadius(phi), 0.01);
    EXPECT_NEAR(t[1].T.translation().x(),
                deg2rad(f[1].lon - f[0].lon) * normalRadius(phi) * std::cos(phi), 0.01);
}

TEST(Eval, ReliabilityCoverageAndOverUnderEstimation) {
    std::vector<eval::EpochError> ep(4);
    const double err[4] = {1.0, 2.0, 3.0, 4.0};
    for (int i = 0; i < 4; ++i) ep[std::size_t(i)].t = i, ep[std::size_t(i)].error_3d = err[i];
    const std::vector<double> t = {0, 1, 2, 3}, r = {1.5, 2.5, 2.0, 3.0};
    const eval::ReliabilityStats s = eval::reliabilityStats(ep, t, r, 0.1);
    EXPECT_EQ(s.epochs, 4u);
    EXPECT_DOUBLE_EQ(s.coverage, 0.5);
    EXPECT_DOUBLE_EQ(s.mean_over_m, 0.5);
    EXPECT_DOUBLE_EQ(s.mean_under_m, 1.0);
    EXPECT_DOUBLE_EQ(s.radius.mean, 2.25);
    // An epoch whose sample has no bound (0 or NaN) is left out, not given its neighbour's.
    const std::vector<double> r0 = {0.0, 2.5, NAN, 3.0};
    const eval::ReliabilityStats z = eval::reliabilityStats(ep, t, r0, 1.5);
    EXPECT_EQ(z.epochs, 2u);
    EXPECT_DOUBLE_EQ(z.coverage, 0.5);
    EXPECT_DOUBLE_EQ(z.radius.mean, 2.75);
}
