// The match defaults and the verdict against KITTI ground truth: register's schedule converges
// from identity on real pairs, and no grossly wrong match is called reliable.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/uncertainty/verdict.hpp"
#include "test_util.hpp"

using namespace ndtslam;

namespace {

// KITTI 00 frames 15-30 (frames 0-14: their ground truth disagrees with the scans).
class KittiPairs : public ::testing::Test {
protected:
    static constexpr int kFirst = 15, kLast = 30;
    void SetUp() override {
        const std::string seq = test::dataPath("kitti00/seq");
        gt_ = io::readKittiPoses(seq + "/poses.txt", seq + "/calib.txt");
        for (int i = kFirst; i <= kLast; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "/velodyne/%06d.bin", i);
            clouds_[i] = voxelDownsample(io::readPointCloud(seq + name), 0.2);
        }
    }
    Eigen::Isometry3d truth(int source, int target) const {
        return gt_[std::size_t(target)].T.inverse() * gt_[std::size_t(source)].T;
    }
    uncertainty::Match match(int source, int target, const Eigen::Isometry3d& guess) const {
        return uncertainty::matchClouds(clouds_.at(source), clouds_.at(target), guess, {});
    }
    static bool within(const Eigen::Isometry3d& T, const Eigen::Isometry3d& truth, double m,
                       double deg) {
        return translationError(T, truth) <= m && rad2deg(rotationError(T, truth)) <= deg;
    }
    io::Trajectory gt_;
    std::map<int, PointCloud> clouds_;
};

TEST_F(KittiPairs, DefaultScheduleConvergesFromIdentityUpTo3p5Metres) {
    int pairs = 0, correct = 0;
    for (int i = kFirst; i < kLast; ++i)
        for (int k = 1; k <= 4 && i + k <= kLast; ++k) {
            const Eigen::Isometry3d t = truth(i, i + k);
            if (t.translation().norm() > 3.5) continue;
            const uncertainty::Match m = match(i, i + k, Eigen::Isometry3d::Identity());
            ++pairs;
            const bool ok = within(m.result.T_target_source, t, 0.10, 0.5);
            correct += ok;
            EXPECT_TRUE(!ok || m.verdict.reliable) << i << " -> " << i + k << ": "
                                                   << m.verdict.reasonText();
        }
    ASSERT_GE(pairs, 40);
    EXPECT_GE(double(correct), 0.95 * pairs) << correct << " of " << pairs;
}

// Gross failures: pairs too far apart for the schedule (stalls near identity) and true motions
// composed with guesses 2-10 m / 10-180 deg off. None of the wrong results may be called
// reliable; the right ones should be.
TEST_F(KittiPairs, NoGrossFailureIsCalledReliable) {
    int wrong = 0, right = 0, right_reliable = 0;
    auto judge = [&](int i, int j, const Eigen::Isometry3d& guess) {
        const uncertainty::Match m = match(i, j, guess);
        const Eigen::Isometry3d t = truth(i, j);
        if (within(m.result.T_target_source, t, 0.10, 0.5)) {
            ++right;
            right_reliable += m.verdict.reliable;
        } else if (!within(m.result.T_target_source, t, 0.3, 1.5)) {
            ++wrong;
            EXPECT_FALSE(m.verdict.reliable)
                << i << " -> " << j << " is " << translationError(m.result.T_target_source, t)
                << " m off but called reliable";
        }
    };
    for (int i = kFirst; i + 10 <= kLast; i += 2) {
        judge(i, i + 1, Eigen::Isometry3d::Identity());
        judge(i, i + 3, Eigen::Isometry3d::Identity());
        judge(i, i + 10, Eigen::Isometry3d::Identity());
        if (i + 15 <= kLast) judge(i, i + 15, Eigen::Isometry3d::Identity());
        const Eigen::Isometry3d t = truth(i, i + 2);
        judge(i, i + 2, t * poseFromXYZRPY(1.6, 1.2, 0, 0, 0, deg2rad(10)));
        judge(i, i + 2, t * poseFromXYZRPY(4.0, 3.0, 0, 0, 0, deg2rad(30)));
        judge(i, i + 2, t * poseFromXYZRPY(8.0, 6.0, 0, 0, 0, deg2rad(90)));
        judge(i, i + 2, t * poseFromXYZRPY(2.0, -3.0, 0, 0, 0, deg2rad(180)));
    }
    EXPECT_GE(wrong, 8);  // the set must contain failures to judge
    ASSERT_GE(right, 5);
    EXPECT_GE(double(right_reliable), 0.9 * right) << right_reliable << " of " << right;
}

TEST(Verdict, EachPieceOfEvidenceCanRefuse) {
    ndt::RegistrationResult r;
    r.converged = true;
    r.matched_fraction = 0.9;
    r.hessian = Matrix6d::Identity();
    r.inlier_distance_m = 0.3;
    r.inlier_fraction = 0.9;
    r.median_residual_m = 0.05;
    uncertainty::VerdictConfig c;
    EXPECT_TRUE(uncertainty::judgeMatch(r, c).reliable);
    // Each of these alone makes it unreliable.
    ndt::RegistrationResult stuck = r;
    stuck.converged = false;
    EXPECT_FALSE(uncertainty::judgeMatch(stuck, c).reliable);
    ndt::RegistrationResult apart = r;
    apart.matched_fraction = 0.3;
    EXPECT_FALSE(uncertainty::judgeMatch(apart, c).reliable);
    ndt::RegistrationResult corridor = r;
    corridor.hessian(0, 0) = 1e-6;  // nothing constrains x
    EXPECT_FALSE(uncertainty::judgeMatch(corridor, c).reliable);
    ndt::RegistrationResult sparse = r;
    sparse.inlier_fraction = 0.4;
    EXPECT_FALSE(uncertainty::judgeMatch(sparse, c).reliable);
    ndt::RegistrationResult distant = r;
    distant.median_residual_m = 0.5;
    EXPECT_FALSE(uncertainty::judgeMatch(distant, c).reliable);
    ndt::RegistrationResult elsewhere = r;
    elsewhere.T_target_source.translation() << 0.2, 0, 0;  // second start ends 20 cm away
    const uncertainty::Verdict w = uncertainty::judgeMatch(r, c, &elsewhere);
    EXPECT_FALSE(w.reliable);
    EXPECT_NEAR(w.second_start_m, 0.2, 1e-12);
    // Without residuals (compute_residual off) they are not judged.
    ndt::RegistrationResult none = r;
    none.inlier_distance_m = 0.0;
    none.inlier_fraction = 0.0;
    EXPECT_TRUE(uncertainty::judgeMatch(none, c).reliable);
}

// The residual statistics of a match: hand-made clouds with known nearest distances.
TEST(Verdict, ResidualStatisticsOfAKnownOffset) {
    PointCloud target, source;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j)
            target.points.emplace_back(0.5f * float(i), 0.5f * float(j), 0.0f);  // a plane
    for (int k = 0; k < 100; ++k)  // 70 points 0.1 m above grid points, 30 at 1 m
        source.points.emplace_back(0.5f * float(k % 40), 0.5f * float(k / 40 + 10),
                                   k < 70 ? 0.1f : 1.0f);
    ndt::NdtConfig c;
    c.resolution = 2.0;
    ndt::Registration reg(c);
    reg.setTarget(target);
    const std::vector<double> d = reg.residuals(source, Eigen::Isometry3d::Identity());
    ASSERT_EQ(d.size(), 100u);
    EXPECT_NEAR(d[0], 0.1, 1e-6);
    EXPECT_NEAR(d[99], 1.0, 1e-6);
    EXPECT_NEAR(reg.meanResidual(source, Eigen::Isometry3d::Identity()), 0.7 * 0.1 + 0.3 * 1.0, 1e-6);
}

}  // namespace
