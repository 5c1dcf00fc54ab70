// End-to-end: the ndtslam binary as a user runs it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "ndtslam/core/se3.hpp"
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
    for (const char* key : {"converged", "iterations", "time_s", "score", "nvtl",
                            "mean_residual_m", "matched_fraction", "hessian"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["hessian"].size(), 6u);
    // rpy_deg agrees with the transform: yaw of the ground truth is about -0.70 deg.
    EXPECT_NEAR(j["rpy_deg"][2].get<double>(), -0.70, 0.1);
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
