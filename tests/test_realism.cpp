// The scan statistics of the realism check on clouds whose answer is known by construction,
// and the command on one real sequence against itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "ndtslam/eval/realism.hpp"
#include "ndtslam/sim/realism.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {
// The points of a grid with spacing s over [x0, x1) x [y0, y1) at height z.
void addFloor(PointCloud& c, double x0, double x1, double y0, double y1, double z, double s) {
    for (double x = x0; x < x1; x += s)
        for (double y = y0; y < y1; y += s) c.points.emplace_back(float(x), float(y), float(z));
}
}  // namespace

TEST(Realism, PlanesLinesAndVolumesAreClassedAsSuch) {
    PointCloud floor;  // 2 m cells from x, y = 2 .. 10: each cell a flat patch
    addFloor(floor, 2.05, 10.0, 2.05, 10.0, -1.7, 0.1);
    const eval::ScanShape f = eval::scanShape(floor);
    EXPECT_EQ(f.cells, 16u);
    EXPECT_DOUBLE_EQ(f.planar, 1.0);
    EXPECT_DOUBLE_EQ(f.ground_share, 1.0);  // every point is its column's lowest

    PointCloud line;  // a pole: one cell column of points along z only
    for (int i = 0; i < 200; ++i) line.points.emplace_back(3.0f, 3.0f, float(-1.9 + 0.019 * i));
    EXPECT_DOUBLE_EQ(eval::scanShape(line).linear, 1.0);

    PointCloud bush;  // uniform in the cube [2, 4)^3: one cell, equal eigenvalues
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(2.0f, 4.0f);
    for (int i = 0; i < 2000; ++i) bush.points.emplace_back(u(rng), u(rng), u(rng));
    const eval::ScanShape b = eval::scanShape(bush);
    EXPECT_EQ(b.cells, 1u);
    EXPECT_DOUBLE_EQ(b.scattered, 1.0);
}

TEST(Realism, RangesAndGroundShareCountPoints) {
    PointCloud c;
    for (int i = 0; i < 30; ++i)
        c.points.emplace_back(5.0f, 0.01f * float(i), -1.0f);  // 5 m: bin 0
    for (int i = 0; i < 10; ++i)
        c.points.emplace_back(50.0f, 0.01f * float(i), -1.0f);  // 50 m: bin 3
    c.points.emplace_back(NAN, 0.0f, 0.0f);                     // skipped
    const eval::ScanShape s = eval::scanShape(c);
    EXPECT_EQ(s.points, 40u);
    ASSERT_EQ(s.range_share.size(), 5u);
    EXPECT_DOUBLE_EQ(s.range_share[0], 0.75);
    EXPECT_DOUBLE_EQ(s.range_share[3], 0.25);
    // A wall 1 m above a floor in the same columns: the floor is ground, the wall is not.
    PointCloud room;
    addFloor(room, 0.05, 2.0, 0.05, 2.0, -1.7, 0.1);  // 400 points in one 2 m column
    for (int i = 0; i < 100; ++i) room.points.emplace_back(1.0f, 0.02f * float(i), -0.7f);
    EXPECT_DOUBLE_EQ(eval::scanShape(room).ground_share, 400.0 / 500.0);
}

TEST(Realism, SpreadGivesTheQuantiles) {
    const eval::Spread s = eval::spread({11, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
    EXPECT_DOUBLE_EQ(s.median, 6.0);
    EXPECT_DOUBLE_EQ(s.p10, 2.0);
    EXPECT_DOUBLE_EQ(s.p90, 10.0);
    EXPECT_DOUBLE_EQ(s.mean, 6.0);
    EXPECT_TRUE(std::isnan(eval::spread({}).median));
}

// A sequence against itself: every statistic the same on both sides, and the step lengths
// those of KITTI's own poses (LiDAR frame) for the same scans.
TEST(Realism, ASequenceAgainstItselfMatchesStatisticForStatistic) {
    TempDir d;
    const std::string seq = dataPath("kitti00/seq");
    const CommandResult r = runCommand("realism '" + seq + "' '" + seq +
                                       "' --scans 6 --quiet --out '" + d.file("out") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(readFile(d.file("out/realism.json")));
    ASSERT_GE(j.size(), 10u);
    for (const auto& row : j) {
        EXPECT_EQ(row["real"], row["simulated"]) << row["statistic"];
        EXPECT_TRUE(row["within"].get<bool>()) << row["statistic"];
    }
    const io::Trajectory gt =
        io::readKittiPoses(seq + "/poses.txt", seq + "/calib.txt", seq + "/times.txt");
    std::vector<double> steps;
    for (std::size_t i = 1; i < 6; ++i)
        steps.push_back((gt[i - 1].T.inverse() * gt[i].T).translation().norm());
    std::sort(steps.begin(), steps.end());
    for (const auto& row : j) {
        if (row["statistic"] == "step length m") {
            EXPECT_NEAR(row["real"]["median"].get<double>(), steps[2], 1e-9);
        }
    }
    EXPECT_EQ(runCommand("realism '" + seq + "' '" + d.file("none") + "' --quiet").exit_code, 2);
}

// The tolerances by hand: a share 0.10 off is within ±0.1 and 0.11 off is not; a factor counts
// both ways; a step error needs its 90th percentile within the factor as well.
TEST(Realism, TolerancesAcceptAndRejectAtTheirEdges) {
    const auto spreadOf = [](double median, double p90) {
        return eval::Spread{median, 0.0, p90, median};
    };
    sim::RealismRow share{"cells scattered", spreadOf(0.40, 0.5), spreadOf(0.30, 0.5),
                          {sim::RealismTolerance::Kind::Absolute, 0.1, false}};
    EXPECT_TRUE(share.within());
    share.simulated.median = 0.289;
    EXPECT_FALSE(share.within());
    sim::RealismRow step{"NDT step error", spreadOf(0.02, 0.05), spreadOf(0.01, 0.10),
                         {sim::RealismTolerance::Kind::Factor, 2.0, true}};
    EXPECT_TRUE(step.within());
    step.simulated.median = 0.0099;  // half of the real one, and a little less
    EXPECT_FALSE(step.within());
    step.simulated.median = 0.03;
    step.simulated.p90 = 0.11;  // the median is fine, the tail is not
    EXPECT_FALSE(step.within());
    sim::RealismRow info{"step length m", spreadOf(1.0, 1.0), spreadOf(9.0, 9.0), {}};
    EXPECT_TRUE(info.within());
    EXPECT_EQ(share.toleranceText(), "±0.1");
    EXPECT_EQ(step.toleranceText(), "×2 (median, p90)");
}
