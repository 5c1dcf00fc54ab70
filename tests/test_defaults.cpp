// The defaults a newcomer gets, against ground truth: register's schedule and verdict, run's
// sensor guess and verdict, eval's reading of a KITTI folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

// Defaults only, from identity: a pair 1 frame apart is right and says so; a pair 15 frames
// (13 m) apart is beyond the schedule's reach, and the output says it cannot be trusted.
TEST(Defaults, RegisterDefaultsGiveAnHonestVerdict) {
    const std::string seq = dataPath("kitti00/seq");
    const io::Trajectory gt = io::readKittiPoses(seq + "/poses.txt", seq + "/calib.txt");
    auto reg = [&](int s, int t) {
        char a[64], b[64];
        std::snprintf(a, sizeof a, "/velodyne/%06d.bin", s);
        std::snprintf(b, sizeof b, "/velodyne/%06d.bin", t);
        return runCommand("register '" + seq + a + "' '" + seq + b + "'");
    };
    const CommandResult near = reg(20, 21);
    ASSERT_EQ(near.exit_code, 0) << near.err;
    const nlohmann::json j = nlohmann::json::parse(near.out);
    Eigen::Isometry3d T;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) T.matrix()(a, b) = j["transform"][a][b].get<double>();
    const Eigen::Isometry3d truth = gt[21].T.inverse() * gt[20].T;
    EXPECT_LT(translationError(T, truth), 0.10);
    EXPECT_TRUE(j["reliable"].get<bool>()) << j["verdict"];
    EXPECT_EQ(near.err, "");

    const CommandResult far = reg(15, 30);
    ASSERT_EQ(far.exit_code, 0) << far.err;
    const nlohmann::json f = nlohmann::json::parse(far.out);
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) T.matrix()(a, b) = f["transform"][a][b].get<double>();
    ASSERT_GT(translationError(T, gt[30].T.inverse() * gt[15].T), 0.3);  // a real failure
    EXPECT_FALSE(f["reliable"].get<bool>());
    EXPECT_NE(far.err.find("warning"), std::string::npos) << far.err;
    EXPECT_NE(far.err.find("not reliable"), std::string::npos) << far.err;
}

// A scan from another place in the middle of a drive (KITTI 07 among KITTI 00's frames): its
// match cannot be right, and run says so in run.json, reliability.csv and on stderr.
TEST(Defaults, RunFlagsAMatchThatCannotBeRight) {
    TempDir tmp;
    std::filesystem::create_directories(tmp.file("seq/velodyne"));
    for (int i = 15; i <= 25; ++i) {
        char src[32], dst[32];
        std::snprintf(src, sizeof src, "%06d.bin", i);
        std::snprintf(dst, sizeof dst, "%06d.bin", i - 15);
        const std::string from = i == 20 ? dataPath("kitti07_keyframes/000002/points.bin")
                                         : dataPath("kitti00/seq/velodyne/") + src;
        std::filesystem::copy_file(from, tmp.file("seq/velodyne/") + dst);
    }
    const CommandResult r = runCommand("run '" + tmp.file("seq") + "' --out '" + tmp.file("out") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("not reliable"), std::string::npos) << r.err;
    std::ifstream f(tmp.file("out/run.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_GE(j["unreliable_matches"].get<int>(), 1);
    std::ifstream rel(tmp.file("out/reliability.csv"));
    std::string line;
    std::getline(rel, line);
    const std::vector<std::string> names = splitCsv(line);
    const auto col = std::size_t(std::find(names.begin(), names.end(), "reliable") - names.begin());
    ASSERT_LT(col, names.size());
    std::vector<std::string> flags;
    while (std::getline(rel, line)) flags.push_back(splitCsv(line)[col]);
    ASSERT_EQ(flags.size(), 11u);
    EXPECT_EQ(flags[5], "0");  // the foreign scan
    for (std::size_t k = 0; k < 5; ++k) EXPECT_EQ(flags[k], "1") << k;
}

// A KITTI folder with no flags: the sensor is guessed (KITTI's HDL-64E: clockwise deskew,
// 0.22 deg vertical correction), and the result beats both no preset and the wrong spin.
TEST(Defaults, KittiFolderWithoutFlagsGetsItsSensorsCorrections) {
    TempDir tmp;
    const std::string seq = dataPath("kitti00/seq");
    auto ate = [&](const std::string& flags, const std::string& name) {
        const std::string out = tmp.file(name);
        const CommandResult r = runCommand("run '" + seq + "' --quiet --out '" + out + "'" + flags);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        const CommandResult e = runCommand("eval --estimate '" + out + "/trajectory.tum' --gt '" +
                                           seq + "/poses.txt' --gt-format kitti --gt-calib '" +
                                           seq + "/calib.txt' --gt-times '" + seq +
                                           "/times.txt' --align se3 --out '" + out + "/eval'");
        EXPECT_EQ(e.exit_code, 0) << e.err;
        std::ifstream f(out + "/eval/summary.json");
        return nlohmann::json::parse(f)["ate_rmse_m"].get<double>();
    };
    const double automatic = ate("", "auto");
    std::ifstream f(tmp.file("auto") + "/run.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["sensor"]["preset"], "kitti");
    EXPECT_EQ(j["config"]["odometry"]["deskew_azimuth"], "cw");
    EXPECT_DOUBLE_EQ(j["config"]["odometry"]["vertical_correction_deg"].get<double>(), 0.22);
    // eval finds KITTI's format, calib.txt and times.txt from --gt alone.
    const CommandResult e = runCommand("eval --estimate '" + tmp.file("auto") +
                                       "/trajectory.tum' --gt '" + seq + "/poses.txt' --align se3 "
                                       "--out '" + tmp.file("plain") + "'");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    std::ifstream g(tmp.file("plain") + "/summary.json");
    const nlohmann::json plain = nlohmann::json::parse(g);
    EXPECT_EQ(plain["gt_format"], "kitti");
    EXPECT_DOUBLE_EQ(plain["ate_rmse_m"].get<double>(), automatic);
    // The same in KITTI's own layout: dataset/poses/00.txt, dataset/sequences/00/calib.txt.
    std::filesystem::create_directories(tmp.file("dataset/poses"));
    std::filesystem::create_directories(tmp.file("dataset/sequences/00"));
    std::filesystem::copy_file(seq + "/poses.txt", tmp.file("dataset/poses/00.txt"));
    for (const char* name : {"calib.txt", "times.txt"})
        std::filesystem::copy_file(seq + "/" + name, tmp.file("dataset/sequences/00/") + name);
    const CommandResult in_layout = runCommand(
        "eval --estimate '" + tmp.file("auto") + "/trajectory.tum' --gt '" +
        tmp.file("dataset/poses/00.txt") + "' --align se3 --out '" + tmp.file("layout") + "'");
    ASSERT_EQ(in_layout.exit_code, 0) << in_layout.err;
    std::ifstream kl(tmp.file("layout") + "/summary.json");
    EXPECT_DOUBLE_EQ(nlohmann::json::parse(kl)["ate_rmse_m"].get<double>(), automatic);
    // The level world: the same trajectory turned (no yaw) by the first pose, z along the
    // first scan's road; the height diagnostic does not depend on the frame.
    const CommandResult lv = runCommand("run '" + seq + "' --quiet --world-frame level --out '" +
                                        tmp.file("level") + "'");
    ASSERT_EQ(lv.exit_code, 0) << lv.err;
    const io::Trajectory first = io::readTum(tmp.file("auto") + "/trajectory.tum");
    const io::Trajectory level = io::readTum(tmp.file("level") + "/trajectory.tum");
    ASSERT_EQ(first.size(), level.size());
    const Eigen::Isometry3d L = level.front().T;
    EXPECT_LT(L.translation().norm(), 1e-9);
    EXPECT_GT(Eigen::AngleAxisd(L.linear()).angle(), deg2rad(0.1));  // the road is not level
    // A tilt about a horizontal axis: no yaw.
    EXPECT_LT(std::abs(Eigen::AngleAxisd(L.linear()).axis().z()), 1e-4);
    for (std::size_t k = 0; k < first.size(); ++k)
        EXPECT_LT(translationError(level[k].T, L * first[k].T), 1e-6) << k;
    std::ifstream lj(tmp.file("level") + "/run.json");
    const nlohmann::json lvj = nlohmann::json::parse(lj);
    EXPECT_EQ(lvj["world_frame"], "level");
    EXPECT_NEAR(lvj["vertical_consistency"]["off_road_m"].get<double>(),
                j["vertical_consistency"]["off_road_m"].get<double>(), 1e-6);
    EXPECT_EQ(runCommand("run '" + seq + "' --world-frame up --out '" + tmp.file("x") + "'").exit_code, 2);
    EXPECT_LT(automatic, ate(" --sensor none", "none"));
    EXPECT_LT(automatic, ate(" --sensor none --deskew ccw --vertical-correction 0.22", "ccw"));
}

// Paper mode is the paper's pipeline: consecutive NDT edges only (no loop closure) and the
// match's pose as it is (no remapping of weak directions); flags turn either back on.
TEST(Defaults, PaperModeClosesNoLoopsAndRemapsNothing) {
    const std::string seq = dataPath("kitti00/seq");
    auto config = [&](const std::string& flags) {
        const CommandResult r = runCommand("run '" + seq + "' --print-config " + flags);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return pipeline::configFromYaml(r.out, "printed").config;
    };
    const graph::SlamConfig paper = config("--mode paper");
    EXPECT_FALSE(paper.loop.enabled);
    EXPECT_FALSE(paper.odometry.remap_degenerate);
    const graph::SlamConfig def = config("");
    EXPECT_TRUE(def.loop.enabled);
    EXPECT_TRUE(def.odometry.remap_degenerate);
    const graph::SlamConfig back = config("--mode paper --loops --remap-degenerate");
    EXPECT_TRUE(back.loop.enabled);
    EXPECT_TRUE(back.odometry.remap_degenerate);
    EXPECT_EQ(runCommand("run '" + seq + "' --loops --no-loops --print-config").exit_code, 2);
    // A YAML file that switches to paper mode gets paper mode's loop setting too.
    TempDir tmp;
    writeFile(tmp.file("p.yaml"), "mode: paper\n");
    EXPECT_FALSE(config("--config '" + tmp.file("p.yaml") + "'").loop.enabled);
}

namespace {
nlohmann::json readJson(const std::string& path) {
    std::ifstream f(path);
    return nlohmann::json::parse(f);
}
}  // namespace

// Setting off from rest: parked cars along the kerb (seed 11) or traffic setting off with the
// ego (seed 4). Dropping every vehicle while slow stalled the first at zero motion (190 m mean
// error over 60 s), keeping them the second (13 m): default mode must follow both. On a drive
// that good a flagged match is a false alarm; more than one scan in fifty flagged would teach
// users to ignore the verdict (an ambiguous match among traffic setting off may be flagged).
TEST(Defaults, RunSetsOffBesideParkedCarsAndAlongsideTraffic) {
    TempDir tmp;
    for (const char* seed : {"11", "4"}) {
        const std::string d = tmp.file(std::string("s") + seed);
        ASSERT_EQ(runCommand("simulate --scenario exp2-sparse-dense --seed " + std::string(seed) +
                             " --duration 8 --no-scans --quiet --out '" + d + "/sim'")
                      .exit_code,
                  0);
        const CommandResult r = runCommand("run '" + d + "/sim' --quiet --out '" + d + "/run'");
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const CommandResult e = runCommand("eval --estimate '" + d + "/run/trajectory.tum' --gt '" + d +
                                           "/sim/gt.tum' --quiet --out '" + d + "/eval'");
        ASSERT_EQ(e.exit_code, 0) << e.err;
        const nlohmann::json s = readJson(d + "/eval/summary.json");
        EXPECT_LT(s["error_3d"]["max"].get<double>(), 0.5) << "seed " << seed;
        const nlohmann::json run = readJson(d + "/run/run.json");
        EXPECT_LE(50 * run["unreliable_matches"].get<int>(), run["scans"].get<int>()) << "seed " << seed;
    }
}

// A common elevation error of the lasers (a calibration error, as KITTI's 0.22 deg) shows in
// run.json, read from the road seen from successive keyframes; corrected, it is gone. On a
// rigid body: the simulated ride biases the reading (docs/method.md).
TEST(Defaults, RunReportsTheLasersCommonElevationError) {
    TempDir tmp;
    const std::string sim = tmp.file("sim");
    ASSERT_EQ(runCommand("simulate --scenario exp5-suburban-normal --duration 12 --elevation-bias -0.3 "
                         "--laser-offsets 0 --ride 0 --quiet --out '" + sim + "'")
                  .exit_code,
              0);
    auto elevation = [&](const std::string& flags, const std::string& name) {
        const CommandResult r = runCommand("run '" + sim + "' --quiet --out '" + tmp.file(name) + "'" + flags);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return readJson(tmp.file(name) + "/run.json")["vertical_consistency"]["elevation_error"];
    };
    const nlohmann::json raw = elevation("", "raw"), fixed = elevation(" --vertical-correction 0.3", "fixed");
    EXPECT_GE(raw["pairs"].get<int>(), 10);
    EXPECT_NEAR(raw["median_deg"].get<double>(), 0.3, 0.08);
    EXPECT_NEAR(fixed["median_deg"].get<double>(), 0.0, 0.08);
    EXPECT_DOUBLE_EQ(fixed["correction_applied_deg"].get<double>(), 0.3);
}

// A simulated HDL-64E drive is in KITTI's folder layout, but its lasers are the simulator's:
// no KITTI correction for it.
TEST(Defaults, SimulatedKittiLayoutIsNotKittisSensor) {
    TempDir tmp;
    const std::string sim = tmp.file("sim");
    ASSERT_EQ(runCommand("simulate --scenario kitti-residential --duration 1 --quiet --out '" + sim + "'").exit_code, 0);
    ASSERT_TRUE(std::filesystem::is_directory(sim + "/velodyne"));
    const CommandResult r = runCommand("run '" + sim + "' --quiet --out '" + tmp.file("run") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = readJson(tmp.file("run") + "/run.json");
    EXPECT_EQ(j["sensor"]["preset"], "hdl64e");
    EXPECT_DOUBLE_EQ(j["config"]["odometry"]["vertical_correction_deg"].get<double>(), 0.0);
}
