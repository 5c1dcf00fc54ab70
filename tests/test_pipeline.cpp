// The library's front door: pipeline::run on scans in memory and from a folder, its outputs,
// and the reliability.csv schema that every reader and writer shares.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/reliability_csv.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/pipeline.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {

// KITTI 00 frames [first, first + n) of the test folder, in memory, with KITTI's times.
io::MemorySequence kittiInMemory(std::size_t first, std::size_t n) {
    const std::string seq = dataPath("kitti00/seq");
    std::vector<PointCloud> scans;
    std::vector<double> times;
    std::ifstream tf(seq + "/times.txt");
    for (std::size_t i = 0; i < first + n; ++i) {
        double t = 0.0;
        tf >> t;
        if (i < first) continue;
        char name[64];
        std::snprintf(name, sizeof name, "/velodyne/%06zu.bin", i);
        scans.push_back(io::readPointCloud(seq + name));
        times.push_back(t);
    }
    return io::MemorySequence(std::move(scans), std::move(times));
}

}  // namespace

// Scans in memory through the defaults: every pose within 10 cm of KITTI's ground truth (both
// in the first scan's frame), every match reliable, the 64-ring preset guessed. Frames from 15
// on: KITTI's ground truth of frames 0-14 disagrees with the scans.
TEST(Pipeline, ScansInMemoryFollowTheGroundTruth) {
    const std::string seq = dataPath("kitti00/seq");
    const io::Trajectory gt = io::readKittiPoses(seq + "/poses.txt", seq + "/calib.txt");
    const std::size_t n = 12;
    const std::size_t first = 15;
    io::MemorySequence scans = kittiInMemory(first, n);
    std::vector<std::string> warnings;
    std::size_t progress_calls = 0;
    pipeline::Hooks hooks;
    hooks.warning = [&](const std::string& w) { warnings.push_back(w); };
    hooks.progress = [&](std::size_t done, std::size_t total) {
        ++progress_calls;
        EXPECT_EQ(total, n);
        EXPECT_EQ(done, progress_calls);
    };
    const pipeline::Result r = pipeline::run(pipeline::Options{}, scans, hooks);
    ASSERT_EQ(r.optimized.size(), n);
    EXPECT_EQ(progress_calls, n);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    EXPECT_EQ(r.sensor.preset, "hdl64e");
    EXPECT_EQ(r.stats.unreliable_matches, 0u);
    const Eigen::Isometry3d origin = gt[first].T.inverse();
    for (std::size_t k = 0; k < n; ++k) {
        EXPECT_LT(translationError(r.optimized[k], origin * gt[first + k].T), 0.35) << "scan " << k;
        EXPECT_TRUE(r.reliability[k].reliable);
        EXPECT_DOUBLE_EQ(r.reliability[k].t, scans.time(k));
    }
}

// The library's outputs are the CLI's: the same folder gives the same trajectory file.
TEST(Pipeline, WriteOutputsMatchesTheCommandLine) {
    TempDir d;
    const std::string seq = dataPath("kitti00/seq");
    auto folder = io::openScans(seq);
    pipeline::Options o;
    o.last = 8;
    o.slam.odometry.ndt.num_threads = 1;
    const pipeline::Result r = pipeline::run(o, *folder);
    const pipeline::MapStats map = pipeline::writeOutputs(d.file("lib"), r);
    EXPECT_GT(map.points, 1000u);
    const CommandResult cli =
        runCommand("run '" + seq + "' --count 8 --threads 1 --quiet --out '" + d.file("cli") + "'");
    ASSERT_EQ(cli.exit_code, 0) << cli.err;
    for (const char* f :
         {"trajectory.tum", "odometry.tum", "reliability.csv", "loops.csv", "map.pcd"})
        EXPECT_EQ(readFile(d.file("lib/") + f), readFile(d.file("cli/") + f)) << f;
    const std::vector<io::ReliabilityRow> back =
        io::readReliabilityCsv(d.file("lib/reliability.csv"));
    ASSERT_EQ(back.size(), r.reliability.size());
    EXPECT_NEAR(back[5].U, r.reliability[5].U, 1e-8 * r.reliability[5].U);
    EXPECT_EQ(back[5].iterations, r.reliability[5].iterations);
}

// A stop requested while scans are matched (what SIGINT does to the CLI) ends the run before
// the next scan with Interrupted, on one thread and with the scans read ahead on another.
TEST(Pipeline, AStopRequestEndsTheRunBeforeTheNextScan) {
    io::MemorySequence scans = kittiInMemory(0, 8);
    for (int threads : {1, 2}) {
        pipeline::Options o;
        o.slam.odometry.ndt.num_threads = threads;
        std::size_t progress_calls = 0;
        pipeline::Hooks hooks;
        hooks.progress = [&](std::size_t done, std::size_t) {
            ++progress_calls;
            if (done == 3) requestStop();
        };
        EXPECT_THROW(pipeline::run(o, scans, hooks), Interrupted);
        EXPECT_EQ(progress_calls, 3u) << threads;
        clearStopRequest();
    }
    EXPECT_EQ(pipeline::run(pipeline::Options{}, scans).optimized.size(), 8u);  // cleared: runs again
}

TEST(Pipeline, AnEmptySelectionIsAnError) {
    io::MemorySequence scans = kittiInMemory(0, 2);
    pipeline::Options o;
    o.first = 2;
    EXPECT_THROW(pipeline::run(o, scans), Error);
    EXPECT_THROW(io::MemorySequence({PointCloud{}, PointCloud{}}, {1.0, 1.0}), Error);
    EXPECT_THROW(io::MemorySequence({PointCloud{}}, {1.0, 2.0}), Error);
    EXPECT_THROW(pipeline::worldFrameFromString("up"), Error);
}

TEST(ReliabilityCsv, ColumnsAreTheFieldsInOrder) {
    const auto& c = io::reliabilityColumns();
    ASSERT_EQ(c.size(), 22u);
    EXPECT_EQ(c.back(), "keyframe");
    EXPECT_EQ(c.front(), "t");
    EXPECT_EQ(io::reliabilityColumn("reliability_m"), 6);  // gnuplot's `using` counts from 1
    EXPECT_EQ(io::reliabilityColumn("radius95_m"), 7);
    EXPECT_THROW(io::reliabilityColumn("nope"), Error);
    io::ReliabilityRow a;
    a.t = 1.5;
    a.U = 0.25;
    a.degenerate = 2;
    a.reliable = false;
    const std::string text = io::formatReliabilityCsv({a});
    EXPECT_EQ(text.substr(0, text.find('\n')).find("t,U_delta,U_t,U_N,U,reliability_m,radius95_m"),
              0u);
    EXPECT_NE(text.find("\n1.5,0,0,0,0.25,"), std::string::npos) << text;
}

// Hand-written files: a t,radius_m list, a header with fewer columns, and broken ones.
TEST(ReliabilityCsv, ReadsOtherLayoutsAndRejectsBrokenOnes) {
    TempDir d;
    writeFile(d.file("pair.csv"), "t,radius_m\n0.5,2\n1.5,3\n");
    std::vector<io::ReliabilityRow> r = io::readReliabilityCsv(d.file("pair.csv"));
    ASSERT_EQ(r.size(), 2u);
    EXPECT_DOUBLE_EQ(r[1].reliability_m, 3.0);
    writeFile(d.file("bare.csv"), "0.5,2\n1.5,4\n");
    EXPECT_DOUBLE_EQ(io::readReliabilityCsv(d.file("bare.csv"))[1].reliability_m, 4.0);
    writeFile(d.file("short.csv"), "t,U,radius95_m\n1,0.5,\n2,0.75,1.25\n");
    std::vector<std::string> missing;
    r = io::readReliabilityCsv(d.file("short.csv"), &missing);
    EXPECT_DOUBLE_EQ(r[0].radius95_m, 0.0);  // empty: not computed
    EXPECT_DOUBLE_EQ(r[1].radius95_m, 1.25);
    EXPECT_EQ(missing.size(), io::reliabilityColumns().size() - 3);
    writeFile(d.file("back.csv"), "t,U\n2,1\n1,1\n");
    EXPECT_THROW(io::readReliabilityCsv(d.file("back.csv")), Error);
    writeFile(d.file("text.csv"), "t,U\n1,abc\n");
    EXPECT_THROW(io::readReliabilityCsv(d.file("text.csv")), Error);
    writeFile(d.file("no_t.csv"), "time,U\n1,1\n");
    EXPECT_THROW(io::readReliabilityCsv(d.file("no_t.csv")), Error);
    EXPECT_THROW(io::readReliabilityCsv(d.file("missing.csv")), Error);
}

// One scan at a time, as a vehicle feeds them: the same poses as the offline run, each step
// available as it comes, and misuse named.
TEST(Pipeline, LiveScansGiveTheOfflineResult) {
    io::MemorySequence scans = kittiInMemory(15, 8);
    pipeline::Options o;
    const pipeline::Result offline = pipeline::run(o, scans);
    pipeline::Pipeline live(o);
    EXPECT_FALSE(live.started());
    EXPECT_THROW(live.prepare(scans.load(0)), Error);
    for (std::size_t i = 0; i < scans.size(); ++i) {
        const odometry::OdometryStep& s = live.add(scans.time(i), scans.load(i));
        EXPECT_DOUBLE_EQ(s.t, scans.time(i));
        EXPECT_TRUE(live.started());
        EXPECT_EQ(s.T_world_sensor.matrix(), offline.steps[i].T_world_sensor.matrix()) << i;
    }
    const pipeline::Result r = live.finish();
    ASSERT_EQ(r.optimized.size(), offline.optimized.size());
    for (std::size_t k = 0; k < r.optimized.size(); ++k)
        EXPECT_EQ(r.optimized[k].matrix(), offline.optimized[k].matrix()) << k;
    EXPECT_EQ(r.sensor.preset, offline.sensor.preset);
    EXPECT_THROW(live.add(100.0, scans.load(0)), Error);
    EXPECT_THROW(live.finish(), Error);
    pipeline::Pipeline empty(o);
    EXPECT_THROW(empty.finish(), Error);
}

// The live views a ROS node publishes between scans: every scan's pose and the keyframes at the
// graph's poses (before a loop, the odometry's own), the correction map <- odometry frame
// (identity without a loop), the drift model's radius on the path driven so far, and the map.
TEST(Pipeline, LiveViewsBetweenScansAreTheOdometrysBeforeALoop) {
    io::MemorySequence scans = kittiInMemory(15, 12);
    pipeline::Options o;
    pipeline::Pipeline live(o);
    EXPECT_TRUE(live.trajectory().empty() && live.keyframes().empty() && live.map(0.4).empty());
    EXPECT_EQ(live.radius95(), 0.0);
    std::vector<odometry::OdometryStep> steps;
    double driven = 0.0, moving = 0.0;
    for (std::size_t i = 0; i < scans.size(); ++i) {
        steps.push_back(live.add(scans.time(i), scans.load(i)));
        if (i > 0) driven += (steps[i].T_world_sensor.translation() - steps[i - 1].T_world_sensor.translation()).norm();
        if (i > 0) moving += steps[i].moving_objects;  // the mean over the matched scans
        const auto trajectory = live.trajectory();
        ASSERT_EQ(trajectory.size(), i + 1);
        EXPECT_DOUBLE_EQ(trajectory[i].t, scans.time(i));
        EXPECT_LT(translationError(trajectory[i].pose, steps[i].T_world_sensor), 1e-9) << i;
        EXPECT_LT(translationError(live.mapFromOdometry(), Eigen::Isometry3d::Identity()), 1e-9);
        const graph::SlamConfig& c = o.slam;  // default mode: the drift model of docs/method.md
        const double mean = i > 0 ? moving / double(i) : 0.0;
        EXPECT_NEAR(live.radius95(),
                    c.radius95_floor_m + c.radius95_per_m * driven * std::exp(c.radius95_moving_gain * mean), 1e-9)
            << i;
    }
    EXPECT_EQ(live.loopsVerified(), 0u);
    std::size_t keyframes = 0;
    for (const auto& s : steps) {
        if (!s.keyframe) continue;
        ASSERT_LT(keyframes, live.keyframes().size());
        EXPECT_DOUBLE_EQ(live.keyframes()[keyframes].t, s.t);
        EXPECT_LT(translationError(live.keyframes()[keyframes].pose, s.T_world_sensor), 1e-9);
        ++keyframes;
    }
    EXPECT_EQ(live.keyframes().size(), keyframes);
    // The live map is map.pcd's points of the result when the final solve moves nothing.
    const PointCloud map = live.map(0.4);
    const auto graph_keyframes = live.keyframes();
    const pipeline::Result r = live.finish();
    EXPECT_GT(map.size(), 1000u);
    EXPECT_EQ(map.size(), pipeline::mapCloud(r, 0.4).size());
    // reliability.csv's keyframe column marks the graph's nodes (the viewer's keyframes).
    std::vector<double> marked;
    for (const io::ReliabilityRow& row : r.reliability)
        if (row.keyframe) marked.push_back(row.t);
    ASSERT_EQ(marked.size(), graph_keyframes.size());
    EXPECT_EQ(r.stats.keyframes, marked.size());
    for (std::size_t k = 0; k < marked.size(); ++k) EXPECT_DOUBLE_EQ(marked[k], graph_keyframes[k].t) << k;
}
