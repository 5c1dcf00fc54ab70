// Core types against hand-derived values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/core/voxel_hash.hpp"

using namespace ndtslam;

TEST(PointCloud, DropNonFiniteCountsAndKeepsIntensityAligned) {
    PointCloud c;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    c.points = {{1, 2, 3}, {nan, 0, 0}, {4, 5, 6}, {0, inf, 0}, {0, 0, -inf}};
    c.intensity = {10, 20, 30, 40, 50};
    EXPECT_EQ(dropNonFinite(c), 3u);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
    EXPECT_EQ(c.intensity[1], 30.0f);
}

TEST(PointCloud, CropRangeKeepsClosedInterval) {
    PointCloud c;
    c.points = {{0.5f, 0, 0}, {1, 0, 0}, {3, 4, 0}, {100, 0, 0}, {100.5f, 0, 0}};
    EXPECT_EQ(cropRange(c, 1.0, 100.0), 2u);
    ASSERT_EQ(c.size(), 3u);
    EXPECT_FLOAT_EQ(c.points[1].norm(), 5.0f);
}

TEST(PointCloud, VoxelDownsampleCentroidPerVoxel) {
    PointCloud c;
    // Voxel 0.5: (0.1,0.1,0.1) and (0.3,0.3,0.3) share voxel (0,0,0); (-0.1,..) is voxel -1
    // (floor, not truncation); (0.6,0,0) is voxel (1,0,0).
    c.points = {{0.1f, 0.1f, 0.1f}, {-0.1f, 0.2f, 0.2f}, {0.3f, 0.3f, 0.3f}, {0.6f, 0, 0},
                {-0.3f, 0.4f, 0.4f}};
    c.intensity = {1, 2, 3, 4, 6};
    const PointCloud d = voxelDownsample(c, 0.5);
    ASSERT_EQ(d.size(), 3u);
    // First-seen order: voxel of point 0, then point 1, then point 3.
    EXPECT_TRUE(d.points[0].isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.2f)));
    EXPECT_TRUE(d.points[1].isApprox(Eigen::Vector3f(-0.2f, 0.3f, 0.3f)));
    EXPECT_TRUE(d.points[2].isApprox(Eigen::Vector3f(0.6f, 0, 0)));
    EXPECT_FLOAT_EQ(d.intensity[0], 2.0f);
    EXPECT_FLOAT_EQ(d.intensity[1], 4.0f);
    EXPECT_FLOAT_EQ(d.intensity[2], 4.0f);
    EXPECT_EQ(voxelDownsample(c, 0.0).size(), c.size());  // 0 = off
}

TEST(PointCloud, VoxelDownsampleIsLinearInSizeOfInput) {
    // 100k points on a 0.05 m lattice collapse to exactly the expected voxel count at 0.2 m.
    PointCloud c;
    for (int x = 0; x < 40; ++x)
        for (int y = 0; y < 50; ++y)
            for (int z = 0; z < 50; ++z) c.points.emplace_back(x * 0.05f + 0.01f, y * 0.05f + 0.01f, z * 0.05f + 0.01f);
    const PointCloud d = voxelDownsample(c, 0.2);
    EXPECT_EQ(d.size(), std::size_t(10 * 13 * 13));
}

TEST(VoxelHash, FindOrInsertAndGrow) {
    VoxelIndexMap m(4);
    bool ins = false;
    for (int i = 0; i < 5000; ++i) {
        EXPECT_EQ(m.findOrInsert(packVoxel(i - 2500, -i, i % 7), i, ins), i);
        EXPECT_TRUE(ins);
    }
    for (int i = 0; i < 5000; ++i) EXPECT_EQ(m.find(packVoxel(i - 2500, -i, i % 7)), i);
    EXPECT_EQ(m.find(packVoxel(1, 2, 3)), -1);
    EXPECT_EQ(m.findOrInsert(packVoxel(0, -2500, 2500 % 7), 99, ins), 2500);
    EXPECT_FALSE(ins);
    EXPECT_EQ(m.size(), 5000u);
    // Negative and positive coordinates never collide.
    EXPECT_NE(packVoxel(-1, 0, 0), packVoxel(1, 0, 0));
    EXPECT_NE(packVoxel(0, -1, 0), packVoxel(0, 0, -1));
}

TEST(SE3, ExpLogRoundTripAndKnownRotation) {
    const Eigen::Vector3d w(0.3, -0.2, 0.9);
    EXPECT_TRUE(logSO3(expSO3(w)).isApprox(w, 1e-12));
    // 90 degrees about z maps x to y.
    const Eigen::Matrix3d R = expSO3(Eigen::Vector3d(0, 0, kPi / 2));
    EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
    EXPECT_NEAR(rad2deg(kPi), 180.0, 1e-12);
}

TEST(SE3, PoseFromXYZRPYIsZYX) {
    const Eigen::Isometry3d T = poseFromXYZRPY(1, 2, 3, 0, 0, kPi / 2);
    EXPECT_TRUE((T * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 3, 3), 1e-12));
    const Eigen::Isometry3d P = poseFromXYZRPY(0, 0, 0, 0, kPi / 2, 0);  // pitch: x -> -z
    EXPECT_TRUE((P * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
}

TEST(SE3, ErrorsOfKnownOffsets) {
    const Eigen::Isometry3d A = poseFromXYZRPY(0, 0, 0, 0, 0, 0);
    const Eigen::Isometry3d B = poseFromXYZRPY(0.03, 0.04, 0, 0, 0, deg2rad(0.1));
    EXPECT_NEAR(translationError(B, A), 0.05, 1e-12);
    EXPECT_NEAR(rad2deg(rotationError(B, A)), 0.1, 1e-9);
}

TEST(SE3, ApplyUpdateIsLeftRotationAndAddedTranslation) {
    Vector6d d;
    d << 1, 2, 3, 0, 0, kPi / 2;
    const Eigen::Isometry3d T = applyUpdate(poseFromXYZRPY(1, 0, 0, 0, 0, 0), d);
    EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(2, 2, 3)));
    EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(SE3, RollPitchYawRoundTrip) {
    const Eigen::Isometry3d T = poseFromXYZRPY(0, 0, 0, 0.1, -0.4, 2.5);
    EXPECT_TRUE(rpyFromRotation(T.linear()).isApprox(Eigen::Vector3d(0.1, -0.4, 2.5), 1e-12));
}
