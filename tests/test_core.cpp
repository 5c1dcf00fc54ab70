// Core types against hand-derived values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

#include "ndtslam/core/cloud_archive.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/core/voxel_hash.hpp"
#include "test_util.hpp"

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

namespace {
PointCloud randomCloud(std::size_t n, float range, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-range, range);
    PointCloud c;
    for (std::size_t i = 0; i < n; ++i) c.points.emplace_back(u(rng), u(rng), 0.1f * u(rng));
    return c;
}
}  // namespace

TEST(CloudArchive, RoundTripWithinHalfAQuantumInMemoryAndOnDisk) {
    // A folder of this test's own: other tests create and remove archives in /tmp meanwhile.
    const ndtslam::test::TempDir tmp;
    const std::string dir = tmp.path;
    for (const std::string& folder : {std::string(), dir}) {
        CloudArchive a(folder);
        EXPECT_EQ(a.onDisk(), !folder.empty());
        const PointCloud c0 = randomCloud(5000, 100.f, 1), c1 = randomCloud(300, 3.f, 2);
        EXPECT_EQ(a.put(c0), 0u);
        EXPECT_EQ(a.put(PointCloud{}), 1u);  // empty clouds are fine
        EXPECT_EQ(a.put(c1), 2u);
        for (const auto& [id, c] : {std::pair<std::size_t, const PointCloud*>{0, &c0}, {2, &c1}}) {
            const PointCloud b = a.get(id);
            ASSERT_EQ(b.size(), c->size());
            float maxabs = 0.f, err = 0.f;
            for (std::size_t i = 0; i < b.size(); ++i) {
                maxabs = std::max(maxabs, c->points[i].cwiseAbs().maxCoeff());
                err = std::max(err, (b.points[i] - c->points[i]).cwiseAbs().maxCoeff());
            }
            // One scale per cloud: max |coordinate| / 32767, rounding error half of it.
            EXPECT_LE(err, 0.5f * maxabs / 32767.f * 1.001f) << folder;
            EXPECT_GT(err, 0.f);
        }
        EXPECT_TRUE(a.get(1).empty());
        // 6 bytes a point: on disk nothing but the table stays in memory.
        if (folder.empty()) EXPECT_GE(a.memoryBytes(), 6u * 5300u);
        else EXPECT_LT(a.memoryBytes(), 1000u);
    }
    // The anonymous file leaves nothing in the folder.
    for (const auto& e : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().rfind(".keyframes.", 0), std::string::npos) << e.path();
}

TEST(VoxelCentroids, SlidingWindowEqualsDownsampleOfTheWindowThroughCompaction) {
    // Twelve clouds marching along x, a window of three: after each step the centroids are
    // those of voxelDownsample over the window's union (as a set; the order is first-seen over
    // the history). Enough voxels leave the window to trigger compaction several times.
    std::vector<PointCloud> clouds;
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < 12; ++k) {
        clouds.push_back(randomCloud(6000, 6.f, 40u + unsigned(k)));
        poses.push_back(poseFromXYZRPY(2.5 * k, 0.3 * k, 0.0, 0.0, 0.0, 0.1 * k));
    }
    auto less = [](const Eigen::Vector3f& x, const Eigen::Vector3f& y) {
        return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
    };
    VoxelCentroids win(0.5);
    const std::size_t W = 3;
    for (std::size_t k = 0; k < clouds.size(); ++k) {
        win.add(clouds[k], poses[k]);
        if (k >= W) win.remove(clouds[k - W], poses[k - W]);
        PointCloud all;
        for (std::size_t i = k >= W ? k - W + 1 : 0; i <= k; ++i) {
            const PointCloud w = transformed(clouds[i], poses[i]);
            all.points.insert(all.points.end(), w.points.begin(), w.points.end());
        }
        std::vector<Eigen::Vector3f> ref = voxelDownsample(all, 0.5).points, got = win.centroids();
        ASSERT_EQ(got.size(), ref.size()) << k;
        ASSERT_EQ(win.size(), ref.size()) << k;
        std::sort(ref.begin(), ref.end(), less);
        std::sort(got.begin(), got.end(), less);
        float err = 0.f;
        for (std::size_t i = 0; i < ref.size(); ++i) err = std::max(err, (got[i] - ref[i]).cwiseAbs().maxCoeff());
        EXPECT_LT(err, 1e-5f) << k;
    }
    // A cloud that was never added cannot be taken back.
    EXPECT_THROW(win.remove(randomCloud(100, 6.f, 99u), poseFromXYZRPY(500, 0, 0, 0, 0, 0)), Error);
}

TEST(VoxelCentroids, EqualsVoxelDownsampleOfTheConcatenationAndPartsSplitIt) {
    const PointCloud a = randomCloud(20000, 10.f, 3), b = randomCloud(20000, 10.f, 4);
    const Eigen::Isometry3d Tb = poseFromXYZRPY(1.5, -2.0, 0.3, 0.0, 0.0, 0.4);
    PointCloud all = a;
    const PointCloud bw = transformed(b, Tb);
    all.points.insert(all.points.end(), bw.points.begin(), bw.points.end());
    const PointCloud ref = voxelDownsample(all, 0.5);
    VoxelCentroids acc(0.5);
    acc.add(a);
    acc.add(b, Tb);
    const std::vector<Eigen::Vector3f> c = acc.centroids();
    ASSERT_EQ(c.size(), ref.size());
    for (std::size_t i = 0; i < c.size(); ++i) EXPECT_LT((c[i] - ref.points[i]).norm(), 1e-4f) << i;
    // Three parts: disjoint, together the same voxels, each a fair share.
    std::size_t total = 0;
    std::vector<Eigen::Vector3f> merged;
    for (unsigned p = 0; p < 3; ++p) {
        VoxelCentroids part(0.5, p, 3);
        part.add(a);
        part.add(b, Tb);
        EXPECT_GT(part.size(), ref.size() / 5) << p;
        total += part.size();
        const auto pc = part.centroids();
        merged.insert(merged.end(), pc.begin(), pc.end());
    }
    EXPECT_EQ(total, ref.size());
    auto less = [](const Eigen::Vector3f& x, const Eigen::Vector3f& y) {
        return std::lexicographical_compare(x.data(), x.data() + 3, y.data(), y.data() + 3);
    };
    std::vector<Eigen::Vector3f> sorted_ref(c);
    std::sort(sorted_ref.begin(), sorted_ref.end(), less);
    std::sort(merged.begin(), merged.end(), less);
    for (std::size_t i = 0; i < merged.size(); ++i) EXPECT_EQ(merged[i], sorted_ref[i]) << i;
}
