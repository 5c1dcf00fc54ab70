// End-to-end: the ndtslam binary as a user runs it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "ndtslam/graph/slam.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "ndtslam/io/files.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

TEST(Cli, RegisterPrintsOneJsonObjectCloseToGroundTruth) {
    const std::string s = dataPath("registration/small_gicp/source.ply");
    const std::string t = dataPath("registration/small_gicp/target.ply");
    const CommandResult r = runCommand("register '" + s + "' '" + t + "' --resolution 2 --voxel 0.1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    Eigen::Isometry3d T;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) T.matrix()(a, b) = j["transform"][a][b].get<double>();
    const Eigen::Isometry3d gt = readMatrix4(dataPath("registration/small_gicp/T_target_source.txt"));
    EXPECT_LT(translationError(T, gt), 0.05);
    EXPECT_LT(rad2deg(rotationError(T, gt)), 0.2);
    // The derived fields agree with the transform: translation_m is its last column, rpy_deg its
    // roll, pitch, yaw (Z-Y-X), yaw of the ground truth about -0.70 deg.
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(j["translation_m"][a].get<double>(), T.translation()(a));
    const Eigen::Matrix3d R = T.rotation();
    EXPECT_NEAR(j["rpy_deg"][0].get<double>(), rad2deg(std::atan2(R(2, 1), R(2, 2))), 1e-9);
    EXPECT_NEAR(j["rpy_deg"][1].get<double>(), rad2deg(-std::asin(R(2, 0))), 1e-9);
    EXPECT_NEAR(j["rpy_deg"][2].get<double>(), rad2deg(std::atan2(R(1, 0), R(0, 0))), 1e-9);
    EXPECT_NEAR(j["rpy_deg"][2].get<double>(), -0.70, 0.1);
    // The clouds matched are the files after the 0.1 m voxel grid.
    EXPECT_EQ(j["source_points"].get<size_t>(), voxelDownsample(io::readPointCloud(s), 0.1).size());
    EXPECT_EQ(j["target_points"].get<size_t>(), voxelDownsample(io::readPointCloud(t), 0.1).size());
    // The Hessian of a converged match on a well-conditioned pair: 6x6, symmetric, positive definite.
    ASSERT_EQ(j["hessian"].size(), 6u);
    Eigen::Matrix<double, 6, 6> H;
    for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) H(a, b) = j["hessian"][a][b].get<double>();
    EXPECT_LT((H - H.transpose()).norm(), 1e-9 * H.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(H);
    EXPECT_GT(eigen.eigenvalues()(0), 0.0);
    EXPECT_GE(j["iterations"].get<int>(), 1);
    EXPECT_LE(j["iterations"].get<int>(), ndt::NdtConfig{}.max_iterations);
    for (const char* share : {"matched_fraction", "inlier_fraction"}) {
        EXPECT_GT(j[share].get<double>(), 0.5) << share;  // the two clouds overlap mostly
        EXPECT_LE(j[share].get<double>(), 1.0) << share;
    }
    EXPECT_EQ(j["verdict"], "reliable");
    EXPECT_TRUE(j["reliable"].get<bool>());
    EXPECT_TRUE(j["converged"].get<bool>());
    EXPECT_GT(j["time_s"].get<double>(), 0.0);
}

TEST(Cli, GuessIsAppliedInDegrees) {
    // A KITTI pair from a guess 0.5 m / 3 deg off: still converges to ground truth.
    const std::string s = dataPath("kitti00/000051.bin"), t = dataPath("kitti00/000050.bin");
    const CommandResult r = runCommand("register '" + s + "' '" + t +
                                       "' --guess 0.5,0.3,0,0,0,3 --resolution 2,1 --neighbors direct1 --threads 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    Eigen::Isometry3d T;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) T.matrix()(a, b) = j["transform"][a][b].get<double>();
    const ScanPair p = loadPair("kitti00_51_50");
    EXPECT_LT(translationError(T, p.T_target_source), 0.05);
    EXPECT_LT(rad2deg(rotationError(T, p.T_target_source)), 0.2);
}

TEST(Cli, BadInputsExitTwoWithOneLine) {
    const std::string s = dataPath("kitti00/000051.bin");
    struct Case {
        std::string args, needle;
    };
    const std::vector<Case> cases = {
        {"register /nonexistent.pcd '" + s + "'", "/nonexistent.pcd: no such file"},
        {"register '" + s + "' '" + s + "' --resolution -1", "--resolution"},
        {"register '" + s + "' '" + s + "' --resolution abc", "--resolution"},
        {"register '" + s + "' '" + s + "' --guess 1,2,3", "--guess"},
        {"register '" + s + "' '" + s + "' --neighbors foo", "unknown mode 'foo'"},
        {"register '" + s + "' '" + s + "' --threads 0", "--threads"},
        {"register '" + s + "' '" + s + "' --voxel -0.1", "--voxel"},
        {"register '" + s + "' '" + s + "' --bogus", "--bogus"},
        {"register '" + s + "'", "TARGET"},
        {"frobnicate", "subcommand"},
    };
    for (const Case& c : cases) {
        const CommandResult r = runCommand(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args;
        EXPECT_TRUE(r.out.empty()) << c.args;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << " -> " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << " -> " << r.err;
    }
}

TEST(Cli, EvalWritesPaperTablesAndSummary) {
    TempDir tmp;
    std::string gt, est;
    for (int i = 0; i <= 100; ++i) {  // east at 1 m/s; estimate 1 m left, 2 m ahead, 0.5 m up
        const double t = 0.1 * i;
        gt += std::to_string(t) + " " + std::to_string(t) + " 0 0 0 0 0 1\n";
        est += std::to_string(t) + " " + std::to_string(t + 2) + " 1 0.5 0 0 0 1\n";
    }
    writeFile(tmp.file("gt.tum"), gt);
    writeFile(tmp.file("est.tum"), est);
    const CommandResult r = runCommand("eval --estimate " + tmp.file("est.tum") + " --gt " +
                                       tmp.file("gt.tum") + " --align none --out " + tmp.file("out"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(listFiles(tmp.file("out")),
              (std::vector<std::string>{"errors.csv", "summary.json", "table.csv", "table.md"}));
    std::ifstream f(tmp.file("out/summary.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["epochs"].get<int>(), 101);
    EXPECT_NEAR(j["lateral"]["mean"].get<double>(), 1.0, 1e-6);
    EXPECT_NEAR(j["longitudinal"]["mean"].get<double>(), 2.0, 1e-6);
    EXPECT_NEAR(j["altitude"]["mean"].get<double>(), 0.5, 1e-6);
    EXPECT_NEAR(j["error_3d"]["mean"].get<double>(), std::sqrt(5.25), 1e-6);
    EXPECT_NEAR(j["paper_2d"]["mean"].get<double>(), 3.0, 1e-6);
    EXPECT_NEAR(j["paper_gradient_2d"].get<double>(), 0.3, 1e-6);  // 3 m over 10 s
    EXPECT_TRUE(j["kitti_t_err_pct"].is_null());                  // 10 m: no 100 m segment
    // --compare prints one row per folder.
    const CommandResult c = runCommand("eval --compare " + tmp.file("out") + " " + tmp.file("out"));
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 4);
    EXPECT_NE(c.out.find("| 1.000 | 2.000 | 0.500 | 3.000 |"), std::string::npos) << c.out;
    EXPECT_EQ(runCommand("eval --compare " + tmp.file("nothing")).exit_code, 2);
}

TEST(Cli, EvalBadInputsExitTwoWithoutOutput) {
    TempDir tmp;
    writeFile(tmp.file("gt.tum"), "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n");
    writeFile(tmp.file("late.tum"), "50 0 0 0 0 0 0 1\n51 1 0 0 0 0 0 1\n");
    writeFile(tmp.file("bad.tum"), "0 0 0 0 0 0 0 1\nfoo\n");
    writeFile(tmp.file("back.tum"), "1 0 0 0 0 0 0 1\n0 1 0 0 0 0 0 1\n");
    const std::string out = tmp.file("out");
    struct Case {
        std::string args, needle;
    };
    const std::vector<Case> cases = {
        {"--estimate " + tmp.file("late.tum") + " --gt " + tmp.file("gt.tum"), "do not overlap"},
        {"--estimate " + tmp.file("bad.tum") + " --gt " + tmp.file("gt.tum"), "bad.tum:2"},
        {"--estimate " + tmp.file("back.tum") + " --gt " + tmp.file("gt.tum"), "not strictly increasing"},
        {"--estimate " + tmp.file("none.tum") + " --gt " + tmp.file("gt.tum"), "no such file"},
        {"--estimate " + tmp.file("gt.tum") + " --gt " + tmp.file("gt.tum") + " --align foo", "unknown alignment"},
        {"--estimate " + tmp.file("gt.tum") + " --gt " + tmp.file("gt.tum") + " --gt-format xyz", "unknown format"},
        {"--estimate " + tmp.file("gt.tum") + " --gt " + tmp.file("gt.tum") +
             " --gt-format gnss-csv --gt-columns time=0,lat=1,speed=2", "unknown column"},
    };
    for (const Case& c : cases) {
        const CommandResult r = runCommand("eval " + c.args + " --out " + out);
        EXPECT_EQ(r.exit_code, 2) << c.args;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << " -> " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << c.args;
    }
}

TEST(Cli, EvalAgainstGnssLogInEnu) {
    // The real OXTS log as ground truth; the estimate is the same track in ENU (from the
    // first fix) shifted 1 m up: altitude error 1 m, horizontal 0 after no alignment.
    TempDir tmp;
    const std::string gt = dataPath("gnss/kitti_raw_gps.txt");
    const CommandResult a = runCommand("eval --estimate " + gt + " --gt " + gt + " --out " + tmp.file("x"));
    EXPECT_EQ(a.exit_code, 2);  // the log is not TUM: named with its line
    EXPECT_NE(a.err.find("kitti_raw_gps.txt:1"), std::string::npos) << a.err;
    std::ifstream f(gt);
    std::string line, tum;
    std::getline(f, line);
    // Build the estimate from a first run's errors.csv (gt_e, gt_n, gt_u columns).
    const std::string cols = " --gt-format gnss-csv --gt-columns time=0,lat=1,lon=2,h=3 ";
    std::string self;
    for (int i = 0; std::getline(f, line) && i < 467; ++i) {
        self += line.substr(0, line.find(' ')) + " 0 0 0 0 0 0 1\n";  // exact GT times
    }
    writeFile(tmp.file("zero.tum"), self);
    const CommandResult b = runCommand("eval --estimate " + tmp.file("zero.tum") + " --gt " + gt +
                                       cols + "--align none --out " + tmp.file("b"));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    std::ifstream csv(tmp.file("b/errors.csv"));
    std::getline(csv, line);
    std::string est;
    while (std::getline(csv, line)) {
        const std::vector<std::string> c = splitCsv(line);
        est += c[0] + " " + c[10] + " " + c[11] + " " + std::to_string(std::stod(c[12]) + 1.0) + " 0 0 0 1\n";
    }
    writeFile(tmp.file("est.tum"), est);
    const CommandResult r = runCommand("eval --estimate " + tmp.file("est.tum") + " --gt " + gt +
                                       cols + "--align none --out " + tmp.file("c"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream s(tmp.file("c/summary.json"));
    const nlohmann::json j = nlohmann::json::parse(s);
    EXPECT_NEAR(j["altitude"]["mean"].get<double>(), 1.0, 1e-6);
    EXPECT_NEAR(j["horizontal"]["mean"].get<double>(), 0.0, 1e-6);
    EXPECT_GT(j["epochs"].get<int>(), 400);
}

TEST(Cli, MapBuiltInPassesEqualsMapBuiltAtOnce) {
    // A map larger than --map-max-voxels is built in several passes over the archived
    // keyframes; the points are the same, only their order differs.
    TempDir tmp;
    const std::string seq = dataPath("kitti00/seq");
    const CommandResult a = runCommand("run " + seq + " --count 12 --quiet --out " + tmp.file("a"));
    const CommandResult b = runCommand("run " + seq + " --count 12 --quiet --map-max-voxels 5000 --out " + tmp.file("b"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_EQ(b.exit_code, 0) << b.err;
    auto passes = [&](const std::string& d) {
        std::ifstream f(tmp.file(d + "/run.json"));
        return nlohmann::json::parse(f)["map_passes"].get<int>();
    };
    EXPECT_EQ(passes("a"), 1);
    EXPECT_GE(passes("b"), 4);
    PointCloud ma = io::readPointCloud(tmp.file("a/map.pcd")), mb = io::readPointCloud(tmp.file("b/map.pcd"));
    ASSERT_EQ(ma.size(), mb.size());
    ASSERT_GT(ma.size(), 20000u);
    auto less = [](const Eigen::Vector3f& x, const Eigen::Vector3f& y) {
        return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
    };
    std::sort(ma.points.begin(), ma.points.end(), less);
    std::sort(mb.points.begin(), mb.points.end(), less);
    EXPECT_TRUE(ma.points == mb.points);
    EXPECT_EQ(readFile(tmp.file("a/trajectory.tum")), readFile(tmp.file("b/trajectory.tum")));
    EXPECT_EQ(runCommand("run " + seq + " --count 3 --quiet --map-max-voxels 10 --out " + tmp.file("c")).exit_code, 2);
}

TEST(Cli, RunWritesTrajectoriesMapAndRunJson) {
    TempDir tmp;
    const std::string out = tmp.file("run");
    const CommandResult r = runCommand("run " + dataPath("kitti00/seq") + " --count 8 --quiet --traffic --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;  // --quiet
    EXPECT_EQ(listFiles(out), (std::vector<std::string>{"loops.csv", "map.pcd", "odometry.tum", "reliability.csv",
                                                        "run.json", "traffic.csv", "trajectory.kitti", "trajectory.tum"}));
    {
        std::ifstream tf(out + "/traffic.csv");
        std::string l;
        int n = 0;
        while (std::getline(tf, l)) ++n;
        EXPECT_EQ(n, 9);  // header + 8 scans
    }
    const io::Trajectory t = io::readTum(out + "/trajectory.tum");
    ASSERT_EQ(t.size(), 8u);
    EXPECT_LT(t[0].T.translation().norm(), 1e-9);  // world = first scan's frame
    std::ifstream f(out + "/run.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["scans"].get<int>(), 8);
    EXPECT_EQ(j["config"]["mode"].get<std::string>(), "default");
    {
        std::ifstream lf(out + "/loops.csv");
        std::string l;
        std::getline(lf, l);
        ASSERT_EQ(splitCsv(l)[5], "accepted") << l;
        int accepted = 0;
        while (std::getline(lf, l)) accepted += splitCsv(l)[5] == "1";
        EXPECT_EQ(j["loops_accepted"].get<int>(), accepted);
    }
    EXPECT_NEAR(j["scans_per_s"].get<double>(), 8.0 / j["time_s"].get<double>(), 1e-6 * j["scans_per_s"].get<double>());
    EXPECT_EQ(j["map_points"].get<size_t>(), io::readPointCloud(out + "/map.pcd").size());
    EXPECT_GT(j["map_points"].get<size_t>(), 1000u);
    std::ifstream rel(out + "/reliability.csv");
    std::string header, row;
    std::getline(rel, header);
    EXPECT_EQ(header.rfind("t,U_delta,U_t,U_N,U,reliability_m,radius95_m", 0), 0u) << header;
    const std::vector<std::string> names = splitCsv(header);
    ASSERT_EQ(names.size(), 22u) << header;
    EXPECT_EQ(names[21], "keyframe");
    EXPECT_EQ(names[15], "distance_m");
    EXPECT_EQ(names[16], "moving_objects");
    EXPECT_EQ(names[17], "moving_mean");
    EXPECT_EQ(names[18], "reliable");
    // A good run (the eval below checks it against ground truth) flags no match.
    EXPECT_EQ(j["unreliable_matches"].get<int>(), 0);
    // Default mode's radius: the drift model, radius95_per_m per metre x exp(radius95_moving_gain
    // x the mean of the moving counts of the matched scans (all but the first) so far).
    int rows = 0, keyframes = 0;
    double moving_sum = 0.0, distance = 0.0;
    while (std::getline(rel, row)) {
        const std::vector<std::string> c = splitCsv(row);
        ASSERT_EQ(c.size(), 22u) << row;
        if (rows == 0) {
            EXPECT_EQ(c[21], "1") << "the first scan is the graph's first node";
        }
        keyframes += c[21] == "1";
        EXPECT_EQ(c[18], "1") << row;
        if (rows > 0) moving_sum += std::stod(c[16]);
        const double mean = rows > 0 ? moving_sum / rows : 0.0;
        EXPECT_NEAR(std::stod(c[17]), mean, 1e-6) << row;
        EXPECT_GE(std::stod(c[15]), distance) << row;
        distance = std::stod(c[15]);
        const graph::SlamConfig shipped;  // default mode's drift model
        EXPECT_NEAR(std::stod(c[6]), shipped.radius95_per_m * distance * std::exp(shipped.radius95_moving_gain * mean),
                    1e-6)
            << row;
        ++rows;
    }
    EXPECT_EQ(rows, 8);
    EXPECT_EQ(keyframes, j["keyframes"].get<int>());
    // distance_m is the path the odometry drove: the sum of odometry.tum's steps.
    const io::Trajectory odo = io::readTum(out + "/odometry.tum");
    double path = 0.0;
    for (std::size_t k = 1; k < odo.size(); ++k)
        path += (odo[k].T.translation() - odo[k - 1].T.translation()).norm();
    EXPECT_NEAR(distance, path, 1e-4);
    EXPECT_GT(path, 4.0);  // ~0.8 m per scan: the odometry moved
    // The evaluation of it against KITTI ground truth runs from the same folder.
    const std::string seq = dataPath("kitti00/seq");
    const CommandResult e = runCommand("eval --estimate " + out + "/trajectory.tum --gt " + seq +
                                       "/poses.txt --gt-format kitti --gt-calib " + seq + "/calib.txt --gt-times " +
                                       seq + "/times.txt --align none --reliability " + out +
                                       "/reliability.csv --out " + tmp.file("eval"));
    ASSERT_EQ(e.exit_code, 0) << e.err;
    std::ifstream sj(tmp.file("eval/summary.json"));
    const nlohmann::json s = nlohmann::json::parse(sj);
    EXPECT_EQ(s["reliability_epochs"].get<int>(), 7);  // 8 scans; the first has no reliability (U = 0)
    // The 95 % radius against the error, recomputed here from the two files: each epoch's
    // error (errors.csv) against the run's radius at that scan (reliability.csv, same times).
    const auto errors = io::readCsvColumns(tmp.file("eval/errors.csv"), {"t", "error_3d_m"});
    const auto radii = io::readCsvColumns(out + "/reliability.csv", {"t", "radius95_m"});
    double covered = 0, bounded = 0, radius_sum = 0;
    for (std::size_t i = 0; i < errors.at("t").size(); ++i)
        for (std::size_t k = 0; k < radii.at("t").size(); ++k)
            if (std::abs(radii.at("t")[k] - errors.at("t")[i]) < 1e-6 && radii.at("radius95_m")[k] > 0.0) {
                ++bounded;
                radius_sum += radii.at("radius95_m")[k];
                covered += radii.at("radius95_m")[k] >= errors.at("error_3d_m")[i] ? 1 : 0;
            }
    ASSERT_EQ(bounded, 7);  // keyframes after the first have a radius
    EXPECT_NEAR(s["coverage_95"].get<double>(), covered / bounded, 1e-12);
    EXPECT_NEAR(s["radius95"]["mean"].get<double>(), radius_sum / bounded, 1e-9);
    EXPECT_TRUE(s["coverage"].is_number());
    // The gradients' std, as the paper's tables define it: the error's std over the duration.
    const double d = s["duration_s"].get<double>();
    EXPECT_NEAR(s["paper_gradient_2d_std"].get<double>(), s["paper_2d"]["std"].get<double>() / d, 1e-12);
    EXPECT_NEAR(s["gradient_3d_std"].get<double>(), s["error_3d"]["std"].get<double>() / d, 1e-12);
    const std::string table = readFile(tmp.file("eval/table.md"));
    EXPECT_NE(table.find("| Mean |"), std::string::npos) << table;  // the paper's layout: rows are statistics
    EXPECT_NE(table.find("| Std |"), std::string::npos) << table;
}

// That definition reproduces the paper's own Std rows of the gradients (Tables 2-7: e.g.
// 3.29 m / 395 s = 0.008 m/s) within 10 %: the paper rounds to 0.001 m/s and gives its
// durations as "about N seconds" (its mean rows are off by as much).
TEST(Cli, GradientStdIsTheErrorStdOverTheDuration) {
    std::ifstream f(dataPath("paper/published_tables.csv"));
    std::string line;
    std::getline(f, line);
    const std::vector<std::string> h = splitCsv(line);
    auto col = [&](const char* name) { return std::size_t(std::find(h.begin(), h.end(), name) - h.begin()); };
    int rows = 0;
    while (std::getline(f, line)) {
        const std::vector<std::string> c = splitCsv(line);
        if (c[col("stat")] != "std") continue;
        const double duration = std::stod(c[col("duration_s")]);
        for (auto [err, grad] : {std::pair{"paper_2d_m", "gradient_2d_m_per_s"}, std::pair{"paper_3d_m", "gradient_3d_m_per_s"}})
            EXPECT_NEAR(std::stod(c[col(err)]) / duration, std::stod(c[col(grad)]), 0.1 * std::stod(c[col(grad)]))
                << line;
        ++rows;
    }
    EXPECT_EQ(rows, 6);
}

TEST(Cli, RunBadInputsExitTwoWithoutOutput) {
    TempDir tmp;
    const std::string out = tmp.file("run");
    std::filesystem::create_directory(tmp.file("empty"));
    std::filesystem::create_directories(tmp.file("broken/velodyne"));
    writeFile(tmp.file("broken/velodyne/000000.bin"), std::string(13, 'x'));
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"run " + tmp.file("missing") + " --out " + out, "no such file or folder"},
        {"run " + tmp.file("empty") + " --out " + out, "contains no .pcd"},
        {"run " + tmp.file("broken") + " --out " + out, "000000.bin"},
        {"run " + dataPath("kitti00/seq") + " --mode fast --out " + out, "unknown mode 'fast'"},
        {"run " + dataPath("kitti00/seq") + " --start 99 --out " + out, "--start"},
        {"run " + dataPath("kitti00/seq") + " --deskew maybe --out " + out, "--deskew"},
    };
    for (const auto& [args, needle] : cases) {
        const CommandResult r = runCommand(args + " --quiet");
        EXPECT_EQ(r.exit_code, 2) << args;
        EXPECT_NE(r.err.find(needle), std::string::npos) << args << " -> " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(std::filesystem::exists(out)) << args;
    }
}

TEST(Cli, EvalAppliesTheLidarToGroundTruthExtrinsic) {
    // GT body drives east; the LiDAR sits 1 m ahead and 0.5 m above the GT body, so the LiDAR
    // poses are GT * X^-1 with X = pose of the GT body in the LiDAR frame = (-1, 0, -0.5).
    TempDir tmp;
    std::string gt, est;
    for (int i = 0; i <= 50; ++i) {
        const double t = 0.1 * i;
        gt += std::to_string(t) + " " + std::to_string(t) + " 0 0 0 0 0 1\n";
        est += std::to_string(t) + " " + std::to_string(t + 1.0) + " 0 0.5 0 0 0 1\n";
    }
    writeFile(tmp.file("gt.tum"), gt);
    writeFile(tmp.file("est.tum"), est);
    const std::string base = "eval --estimate " + tmp.file("est.tum") + " --gt " + tmp.file("gt.tum") + " --align none ";
    ASSERT_EQ(runCommand(base + "--out " + tmp.file("a")).exit_code, 0);
    ASSERT_EQ(runCommand(base + "--extrinsic -1,0,-0.5,0,0,0 --out " + tmp.file("b")).exit_code, 0);
    std::ifstream fa(tmp.file("a/summary.json")), fb(tmp.file("b/summary.json"));
    const nlohmann::json a = nlohmann::json::parse(fa), b = nlohmann::json::parse(fb);
    EXPECT_NEAR(a["error_3d"]["mean"].get<double>(), std::sqrt(1.25), 1e-6);
    EXPECT_NEAR(b["error_3d"]["mean"].get<double>(), 0.0, 1e-6);
}

// --max-dt is the largest gap eval interpolates across: an estimate every 1 s and ground truth
// every 0.5 s associate at all 21 ground-truth epochs with gaps of 0.5 s allowed, and only at
// the 11 that coincide with an estimate sample with 0.4 s.
TEST(Cli, EvalInterpolatesOnlyAcrossMaxDt) {
    TempDir tmp;
    std::string gt, est;
    for (int i = 0; i <= 20; ++i) gt += std::to_string(0.5 * i) + " " + std::to_string(0.5 * i) + " 0 0 0 0 0 1\n";
    for (int i = 0; i <= 10; ++i) est += std::to_string(i) + " " + std::to_string(i) + " 0 0 0 0 0 1\n";
    writeFile(tmp.file("gt.tum"), gt);
    writeFile(tmp.file("est.tum"), est);
    const std::string base = "eval --quiet --estimate " + tmp.file("est.tum") + " --gt " + tmp.file("gt.tum") + " ";
    ASSERT_EQ(runCommand(base + "--max-dt 0.5 --out " + tmp.file("a")).exit_code, 0);
    ASSERT_EQ(runCommand(base + "--max-dt 0.4 --out " + tmp.file("b")).exit_code, 0);
    EXPECT_EQ(nlohmann::json::parse(readFile(tmp.file("a/summary.json")))["epochs"], 21);
    EXPECT_EQ(nlohmann::json::parse(readFile(tmp.file("b/summary.json")))["epochs"], 11);
}

TEST(Cli, RunConfigRoundTripsAndRejectsUnknownKeys) {
    TempDir tmp;
    const CommandResult p = runCommand("run --print-config --mode paper");
    ASSERT_EQ(p.exit_code, 0) << p.err;
    EXPECT_NE(p.out.find("mode: paper"), std::string::npos);
    EXPECT_NE(p.out.find("neighbors: radius"), std::string::npos);  // the paper preset
    writeFile(tmp.file("c.yaml"), p.out);
    const CommandResult q = runCommand("run --print-config --config " + tmp.file("c.yaml"));
    EXPECT_EQ(q.out, p.out);  // what is printed reads back to the same configuration
    // Flags override the file.
    const CommandResult r = runCommand("run --print-config --config " + tmp.file("c.yaml") + " --deskew cw");
    EXPECT_EQ(pipeline::configFromYaml(r.out, "printed").config.odometry.deskew_azimuth, -1);
    writeFile(tmp.file("bad.yaml"), "voxle: 0.3\n");
    const CommandResult b = runCommand("run " + dataPath("kitti00/seq") + " --out " + tmp.file("o") +
                                       " --config " + tmp.file("bad.yaml"));
    EXPECT_EQ(b.exit_code, 2);
    EXPECT_NE(b.err.find("bad.yaml: unknown key 'voxle'"), std::string::npos) << b.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o")));
}

TEST(Cli, RunEdgeModelsGiveDifferentRadii) {
    // Same odometry, four edge models: the radius95 of the last scan differs (paper's eq 8-10
    // is the most pessimistic on KITTI; fixed and scaled Hessian measured 1.25 and 1.39 mm).
    // (The graph's radius: default mode's drift model would not see the edges.)
    TempDir tmp;
    writeFile(tmp.file("graph.yaml"), "radius95_per_m: 0\n");
    std::map<std::string, double> last;
    for (const std::string m : {"paper", "hessian", "fixed", "geometry"}) {
        const CommandResult r = runCommand("run " + dataPath("kitti00/seq") + " --count 12 --quiet --edge-model " + m +
                                           " --config " + tmp.file("graph.yaml") + " --out " + tmp.file(m));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        std::ifstream f(tmp.file(m + "/reliability.csv"));
        std::string line, prev;
        while (std::getline(f, line)) prev = line;
        const std::vector<std::string> c = splitCsv(prev);
        last[m] = std::stod(c[6]);
        EXPECT_GT(last[m], 0.0) << m;
    }
    EXPECT_GT(last["paper"], last["fixed"]);
    EXPECT_GT(last["paper"], last["hessian"]);
    EXPECT_GT(std::abs(last["fixed"] - last["hessian"]), 0.05 * last["fixed"]);
    EXPECT_GT(std::abs(last["geometry"] - last["paper"]), 0.05 * last["paper"]);
    EXPECT_EQ(runCommand("run " + dataPath("kitti00/seq") + " --edge-model magic --out " + tmp.file("x")).exit_code, 2);
}

TEST(Cli, InfoDescribesFoldersAndFiles) {
    const CommandResult a = runCommand("info " + dataPath("kitti00/seq"));
    ASSERT_EQ(a.exit_code, 0) << a.err;
    EXPECT_NE(a.out.find("31 scans"), std::string::npos) << a.out;
    EXPECT_NE(a.out.find("10.00 Hz"), std::string::npos) << a.out;
    const CommandResult b = runCommand("info " + dataPath("kitti07_keyframes/000000/points.bin"));
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.out.find("12-byte records"), std::string::npos) << b.out;
    EXPECT_EQ(runCommand("info /nonexistent").exit_code, 2);
}

TEST(Cli, RunClosesTheLoopOfAnOutAndBackDrive) {
    // KITTI 00 frames 0..30 then back 29..0 (26 m out and back): loop candidates appear after
    // 30 m travelled; the verified loops pull the end back onto the start.
    TempDir tmp;
    std::filesystem::create_directories(tmp.file("seq/velodyne"));
    int n = 0;
    auto add = [&](int frame) {
        char src[32], dst[32];
        std::snprintf(src, sizeof src, "%06d.bin", frame);
        std::snprintf(dst, sizeof dst, "%06d.bin", n++);
        std::filesystem::create_symlink(dataPath("kitti00/seq/velodyne/") + src, tmp.file("seq/velodyne/") + dst);
    };
    for (int i = 0; i <= 30; ++i) add(i);
    for (int i = 29; i >= 0; --i) add(i);
    // The way back plays the scans backwards: their motion distortion is that of driving
    // forward, which a deskew with the (reversed) estimated motion would double.
    const CommandResult r =
        runCommand("run " + tmp.file("seq") + " --sensor none --quiet --out " + tmp.file("out"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(tmp.file("out/run.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_GE(j["loops_accepted"].get<int>(), 2);  // attempts are 5 m of travel apart
    const io::Trajectory odo = io::readTum(tmp.file("out/odometry.tum"));
    const io::Trajectory opt = io::readTum(tmp.file("out/trajectory.tum"));
    // The last scan is the first scan: its true pose is the identity.
    const double e_odo = odo.back().T.translation().norm(), e_opt = opt.back().T.translation().norm();
    EXPECT_LT(e_opt, e_odo);  // measured: 2.6 cm -> 0.9 cm
    EXPECT_LT(e_opt, 0.02);
}
