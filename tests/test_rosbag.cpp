// ROS1 bags: PointCloud2 layouts decoded exactly, bag errors named, ground truth
// from NavSatFix / Odometry, and the simulator's bag equal to its folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/pointcloud2.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;
namespace fs = std::filesystem;

namespace {

// The formula of tests/data/bags/make_bags.py.
constexpr int kPoints = 40;
constexpr double kT0 = 1600000000.0;
Eigen::Vector3f expectedPoint(int s, int k) {
    return Eigen::Vector3f(float(1 + 0.5 * k + s), float(-2 + 0.25 * k), float(0.125 * k - 1));
}

std::string bagDir() { return NDTSLAM_TEST_BAGS; }
#define NEED_BAGS()                                                                   \
    if (bagDir().empty()) {                                                           \
        GTEST_SKIP() << "python3-rosbag not found at configure time: no test bags"; \
    }                                                                                 \
    if (!io::rosbagSupported()) {                                                     \
        GTEST_SKIP() << "built without ROS bag support";                             \
    }

// Every point of every scan against the formula; `nan`: points k % 5 == 3 were NaN padding.
void checkBag(const std::string& name, bool nan, bool has_time) {
    auto seq = io::openBagSequence(bagDir() + "/" + name, {});
    ASSERT_EQ(seq->size(), 3u) << name;
    for (std::size_t s = 0; s < seq->size(); ++s) {
        EXPECT_NEAR(seq->time(s), kT0 + 0.1 * double(s), 1e-6) << name;  // header stamp, not receive time
        const PointCloud c = seq->load(s);
        std::size_t i = 0;
        for (int k = 0; k < kPoints; ++k) {
            if (nan && k % 5 == 3) continue;
            ASSERT_LT(i, c.size()) << name;
            EXPECT_EQ(c.points[i], expectedPoint(int(s), k)) << name << " scan " << s << " point " << k;
            ASSERT_TRUE(c.hasIntensity()) << name;
            EXPECT_EQ(c.intensity[i], float(k % 200)) << name;
            ASSERT_EQ(c.hasTime(), has_time) << name;
            if (has_time) {
                EXPECT_NEAR(c.time[i], k * 1e-4, 2e-6) << name << " point " << k;
            }
            ++i;
        }
        EXPECT_EQ(i, c.size()) << name;
    }
}

std::string cutFile(const std::string& from, const std::string& to, double keep) {
    std::ifstream f(from, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    writeFile(to, bytes.substr(0, std::size_t(double(bytes.size()) * keep)));
    return to;
}

}  // namespace

// Hand-made buffers: no bag needed.
TEST(PointCloud2, BigEndianInt16AndFloat64FieldsDecodeExactly) {
    io::PointCloud2View v;
    v.height = 1;
    v.width = 2;
    v.point_step = 32;
    v.row_step = 64;
    v.is_bigendian = true;
    v.fields = {{"x", 0, 8, 1}, {"y", 8, 8, 1}, {"z", 16, 8, 1}, {"intensity", 24, 3, 1}};
    std::vector<std::uint8_t> data(64, 0);
    auto putBE = [&](std::size_t at, const void* src, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(src);
        for (std::size_t i = 0; i < n; ++i) data[at + i] = b[n - 1 - i];
    };
    const double xyz[2][3] = {{1.5, -2.25, 3.0}, {100.125, 0.0, -7.5}};
    const std::int16_t inten[2] = {-300, 1200};
    for (int p = 0; p < 2; ++p) {
        for (int a = 0; a < 3; ++a) putBE(std::size_t(32 * p + 8 * a), &xyz[p][a], 8);
        putBE(std::size_t(32 * p + 24), &inten[p], 2);
    }
    v.data = data.data();
    v.data_size = data.size();
    io::PointCloud2Info info;
    const PointCloud c = io::decodePointCloud2(v, 0.0, "buf", &info);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c.points[0], Eigen::Vector3f(1.5f, -2.25f, 3.0f));
    EXPECT_EQ(c.points[1], Eigen::Vector3f(100.125f, 0.0f, -7.5f));
    EXPECT_EQ(c.intensity[0], -300.0f);
    EXPECT_EQ(c.intensity[1], 1200.0f);
    EXPECT_FALSE(c.hasTime());
    EXPECT_EQ(info.intensity_field, "intensity");
}

TEST(PointCloud2, LayoutsThatDoNotFitTheDataAreErrors) {
    std::vector<std::uint8_t> data(48, 0);
    io::PointCloud2View v;
    v.height = 1;
    v.width = 4;
    v.point_step = 12;
    v.row_step = 48;
    v.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}};
    v.data = data.data();
    v.data_size = data.size();
    EXPECT_EQ(io::decodePointCloud2(v, 0.0, "ok").size(), 4u);
    auto expectError = [&](io::PointCloud2View bad, const std::string& needle) {
        try {
            io::decodePointCloud2(bad, 0.0, "msg");
            ADD_FAILURE() << "no error for " << needle;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    auto b = v;
    b.data_size = 40;  // truncated data
    expectError(b, "data holds 40 bytes");
    b = v;
    b.fields[2].offset = 10;  // z past the point
    expectError(b, "does not fit point_step");
    b = v;
    b.fields.pop_back();  // no z
    expectError(b, "without x, y and z");
    b = v;
    b.row_step = 40;
    expectError(b, "row_step");
    b = v;
    b.fields[0].datatype = 9;
    expectError(b, "unknown datatype");
    b = v;
    b.height = 0x40000000;  // declared size far beyond the data: no allocation, an error
    expectError(b, "data holds");
}

TEST(PointCloud2, TimesOutsideOneSecondOfTheStampAreIgnored) {
    std::vector<float> data = {1, 2, 3, 0.05f, 4, 5, 6, 7.0f};  // 7 s: not a sweep offset
    io::PointCloud2View v;
    v.height = 1;
    v.width = 2;
    v.point_step = 16;
    v.row_step = 32;
    v.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"time", 12, 7, 1}};
    v.data = reinterpret_cast<const std::uint8_t*>(data.data());
    v.data_size = 32;
    io::PointCloud2Info info;
    const PointCloud c = io::decodePointCloud2(v, 0.0, "m", &info);
    EXPECT_FALSE(c.hasTime());
    EXPECT_NE(info.time_note.find("ignored"), std::string::npos);
    data[7] = -0.02f;
    const PointCloud d = io::decodePointCloud2(v, 0.0, "m", &info);
    ASSERT_TRUE(d.hasTime());
    EXPECT_FLOAT_EQ(d.time[1], -0.02f);
}

TEST(Rosbag, EveryFieldLayoutAndCompressionRoundTripsExactly) {
    NEED_BAGS();
    checkBag("velodyne.bag", false, true);     // float32 + uint16 ring + float32 time, uncompressed
    checkBag("float64_be.bag", false, false);  // float64 big endian, gaps, row padding, bz2
    checkBag("ouster_nan.bag", true, true);    // organized, NaN padding, uint32 ns time, lz4
    checkBag("hesai.bag", false, true);        // float64 absolute time stamps
}

TEST(Rosbag, TopicsAreListedAndChosen) {
    NEED_BAGS();
    const std::string multi = bagDir() + "/multi.bag";
    const auto topics = io::bagTopics(multi);
    ASSERT_EQ(topics.size(), 4u);
    EXPECT_EQ(topics[0].name, "/fix");
    EXPECT_EQ(topics[0].type, "sensor_msgs/NavSatFix");
    EXPECT_EQ(topics[0].messages, 5u);
    EXPECT_NEAR(topics[0].t0, kT0 + 0.05, 1e-6);  // receive times
    EXPECT_NEAR(topics[0].t1, kT0 + 4.05, 1e-6);
    try {
        io::openBagSequence(multi, {});
        ADD_FAILURE() << "two PointCloud2 topics need --topic";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/other_points"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("/velodyne_points"), std::string::npos) << e.what();
    }
    io::BagScanOptions o;
    o.topic = "/other_points";
    auto seq = io::openBagSequence(multi, o);
    ASSERT_EQ(seq->size(), 3u);
    // This topic's time field holds zeros: constant over the scan, it says nothing of the sweep.
    EXPECT_FALSE(seq->load(0).hasTime());
    // Said once, in the sequence's warnings (the library prints nothing).
    ASSERT_EQ(seq->warnings.size(), 1u);
    EXPECT_NE(seq->warnings[0].find("same value for every point"), std::string::npos) << seq->warnings[0];
    EXPECT_EQ(seq->time_field, "");
    o.topic = "/velodyne_points";
    const auto velodyne = io::openBagSequence(multi, o);
    EXPECT_NEAR(velodyne->load(0).time.back(), (kPoints - 1) * 1e-4, 1e-6);
    EXPECT_TRUE(velodyne->warnings.empty());
    EXPECT_EQ(velodyne->time_field, "time");
    o.topic = "/fix";
    EXPECT_THROW(io::openBagSequence(multi, o), Error);  // wrong type
}

TEST(Rosbag, NavSatFixAndOdometryAsGroundTruth) {
    NEED_BAGS();
    const std::string multi = bagDir() + "/multi.bag";
    const auto fixes = io::readBagNavSatFix(multi, "/fix");
    ASSERT_EQ(fixes.size(), 4u);  // the NO_FIX message is left out
    EXPECT_NEAR(fixes[2].t, kT0 + 3.0, 1e-6);
    EXPECT_NEAR(fixes[2].lat, 22.3 + 3e-5, 1e-12);
    EXPECT_NEAR(fixes[2].lon, 114.17 + 6e-5, 1e-12);
    EXPECT_NEAR(fixes[2].h, 10.3, 1e-12);
    ASSERT_TRUE(fixes[0].sd_e && fixes[0].sd_n && fixes[0].sd_u);
    EXPECT_NEAR(*fixes[0].sd_e, 0.2, 1e-12);
    EXPECT_NEAR(*fixes[0].sd_n, 0.3, 1e-12);
    EXPECT_NEAR(*fixes[0].sd_u, 0.5, 1e-12);
    const io::Trajectory odo = io::readBagOdometry(multi, "/odom");
    ASSERT_EQ(odo.size(), 5u);
    for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(odo[k].t, kT0 + 0.5 * k, 1e-6);
        EXPECT_TRUE(odo[k].T.translation().isApprox(Eigen::Vector3d(2.0 * k, -1.0 * k, 0.5), 1e-12));
        const Eigen::Matrix3d R = odo[k].T.linear();
        EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), 0.1 * k, 1e-12);
    }
    EXPECT_THROW(io::readBagOdometry(multi, "/fix"), Error);
    EXPECT_THROW(io::readBagNavSatFix(multi, "/nope"), Error);
}

TEST(Rosbag, BrokenBagsAreErrorsNamingTheBag) {
    NEED_BAGS();
    TempDir d;
    const std::string velo = bagDir() + "/velodyne.bag";
    // Truncated at several points, a header only, random bytes after the magic, not a bag.
    std::vector<std::string> broken;
    for (double keep : {0.1, 0.5, 0.9, 0.99}) broken.push_back(cutFile(velo, d.file("cut" + std::to_string(int(keep * 100)) + ".bag"), keep));
    writeFile(d.file("magic.bag"), "#ROSBAG V2.0\n");
    std::string junk = "#ROSBAG V2.0\n";
    for (int i = 0; i < 5000; ++i) junk.push_back(char((i * 7919) % 251));
    writeFile(d.file("junk.bag"), junk);
    writeFile(d.file("text.bag"), "hello\n");
    for (const char* n : {"magic.bag", "junk.bag", "text.bag"}) broken.push_back(d.file(n));
    {
        std::ifstream f(velo, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        for (std::size_t i = bytes.size() / 3; i < bytes.size() / 3 + 200; ++i) bytes[i] = char(0xff);
        writeFile(d.file("flipped.bag"), bytes);
    }
    // Every cut, the bare header, junk and text: an error naming the bag (the record walk
    // finds a record running past the end, or no records, before rosbag reads anything).
    for (const auto& b : broken) {
        std::string error;
        try {
            auto seq = io::openBagSequence(b, {});
            for (std::size_t i = 0; i < seq->size(); ++i) seq->load(i);
        } catch (const Error& e) {
            error = e.what();
        }
        EXPECT_NE(error.find(b), std::string::npos) << b << " read without an error: " << error;
    }
    // Bytes overwritten inside a message's point data keep the record structure intact, and a
    // bag has no checksums: it reads, all 3 scans, and the first scan's first point is right.
    auto flipped = io::openBagSequence(d.file("flipped.bag"), {});
    EXPECT_EQ(flipped->size(), 3u);
    EXPECT_EQ(flipped->load(0).points.front(), expectedPoint(0, 0));
    // The same through the CLI: exit 2, one line naming the bag, no output folder.
    for (const auto& b : {d.file("cut50.bag"), d.file("junk.bag"), d.file("text.bag")}) {
        const auto r = runCommand("run '" + b + "' --out '" + d.file("out") + "' --quiet");
        EXPECT_EQ(r.exit_code, 2) << b << ": " << r.err;
        EXPECT_NE(r.err.find(b), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(d.file("out"))) << b;
    }
}

TEST(Rosbag, CliErrorsForTopicsAndTypes) {
    NEED_BAGS();
    TempDir d;
    const std::string out = d.file("out");
    struct Case {
        std::string args, needle;
    };
    const std::string multi = bagDir() + "/multi.bag", str = bagDir() + "/string.bag";
    const std::string est = d.file("est.tum");
    writeFile(est, "1600000000 0 0 0 0 0 0 1\n1600000001 1 0 0 0 0 0 1\n");
    const std::vector<Case> cases = {
        {"run '" + multi + "' --out '" + out + "'", "choose one with --topic"},
        {"run '" + multi + "' --topic /nope --out '" + out + "'", "has no topic '/nope'"},
        {"run '" + multi + "' --topic /fix --out '" + out + "'", "has type sensor_msgs/NavSatFix"},
        {"run '" + str + "' --out '" + out + "'", "no sensor_msgs/PointCloud2 topic"},
        {"run '" + bagDir() + "/bad_layout.bag' --out '" + out + "'", "does not fit point_step"},
        {"run '" + multi + "' --topic /velodyne_points --start-time 5 --out '" + out + "'", "--start-time"},
        {"run '" + multi + "' --topic /velodyne_points --duration -1 --out '" + out + "'", "--duration"},
        {"info '" + multi + "' --topic /odom", "has type nav_msgs/Odometry"},
        {"run '" + dataPath("kitti00") + "' --topic /x --out '" + out + "'", "applies to ROS bags only"},
        {"eval --estimate '" + est + "' --gt '" + multi + "' --out '" + out + "'",
         "choose one with --gt-topic"},
        {"eval --estimate '" + est + "' --gt '" + multi + "' --gt-topic /velodyne_points --out '" + out + "'",
         "expected sensor_msgs/NavSatFix or nav_msgs/Odometry"},
    };
    for (const auto& c : cases) {
        const auto r = runCommand(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
    const auto info = runCommand("info '" + multi + "'");
    EXPECT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("/odom  nav_msgs/Odometry  5 messages"), std::string::npos) << info.out;
}

// The simulator writes the same drive as a folder and as a bag (C++ writer): the bag's scans
// are the folder's, with times; `run` on both gives the same trajectory when deskewing is off.
TEST(Rosbag, SimulatedBagEqualsItsFolder) {
    if (!io::rosbagSupported()) GTEST_SKIP() << "built without ROS bag support";
    TempDir d;
    const std::string sim = d.file("sim"), bag = d.file("sim.bag");
    auto r = runCommand("simulate --scenario exp3-dense-normal --duration 4 --out '" + sim + "' --bag '" + bag + "' --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    io::BagScanOptions o;
    o.topic = "/velodyne_points";
    auto seq = io::openBagSequence(bag, o);
    ASSERT_EQ(seq->size(), 40u);
    const io::Trajectory gt = io::readTum(sim + "/gt.tum");
    const io::Trajectory gt_bag = io::readBagOdometry(bag, "/ground_truth/odometry");
    ASSERT_EQ(gt_bag.size(), gt.size());
    for (std::size_t k = 0; k < seq->size(); ++k) {
        EXPECT_NEAR(seq->time(k), gt[k].t, 1e-6);
        EXPECT_TRUE(gt_bag[k].T.isApprox(gt[k].T, 1e-8));
    }
    for (std::size_t k : {std::size_t(0), std::size_t(39)}) {
        char name[32];
        std::snprintf(name, sizeof(name), "/velodyne/%06zu.bin", k);
        std::ifstream f(sim + name, std::ios::binary);
        std::vector<float> raw((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
        std::string bytes = readFile(sim + name);
        const PointCloud c = seq->load(k);
        ASSERT_EQ(bytes.size(), c.size() * 16);
        ASSERT_TRUE(c.hasTime());
        for (std::size_t i = 0; i < c.size(); ++i) {
            float v[4];
            std::memcpy(v, bytes.data() + 16 * i, 16);
            ASSERT_EQ(c.points[i], Eigen::Vector3f(v[0], v[1], v[2])) << k << " " << i;
            ASSERT_EQ(c.intensity[i], v[3]);
            ASSERT_LE(std::abs(c.time[i]), 0.05f);  // within half a 10 Hz sweep of the stamp
        }
        // Clockwise from -x: the first firings are the earliest.
        EXPECT_LT(c.time.front(), -0.049f);
        EXPECT_GT(c.time.back(), 0.049f);
    }
    ASSERT_EQ(runCommand("run '" + sim + "' --deskew off --out '" + d.file("rf") + "' --no-loops --quiet").exit_code, 0);
    ASSERT_EQ(runCommand("run '" + bag + "' --deskew off --out '" + d.file("rb") + "' --no-loops --quiet").exit_code, 0);
    EXPECT_EQ(readFile(d.file("rf") + "/trajectory.tum"), readFile(d.file("rb") + "/trajectory.tum"));
    const auto fixes = io::readBagNavSatFix(bag, "/gnss/fix");
    EXPECT_EQ(fixes.size(), 4u);  // 1 Hz over 4 s
}

// GNSS priors from the bag put the trajectory into ENU: against the simulator's truth
// without any alignment the error is at the simulated receiver's level (0.1 m / 0.15 m).
TEST(Rosbag, GnssPriorsFromTheBagGiveAnAbsoluteTrajectory) {
    if (!io::rosbagSupported()) GTEST_SKIP() << "built without ROS bag support";
    TempDir d;
    const std::string sim = d.file("sim"), bag = d.file("sim.bag");
    ASSERT_EQ(runCommand("simulate --scenario exp1-sparse-normal --duration 8 --out '" + sim + "' --no-scans --bag '" +
                         bag + "' --quiet").exit_code, 0);
    // The scenario's ENU origin (scenario.json "origin": [lat, lon, h]).
    const std::string sj = readFile(sim + "/scenario.json");
    const auto at = sj.find("\"origin\"");
    ASSERT_NE(at, std::string::npos);
    std::string origin = sj.substr(sj.find('[', at) + 1, sj.find(']', at) - sj.find('[', at) - 1);
    origin.erase(std::remove_if(origin.begin(), origin.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)); }), origin.end());
    auto r = runCommand("run '" + bag + "' --topic /velodyne_points --gnss-topic /gnss/fix --origin " + origin +
                        " --out '" + d.file("g") + "' --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(readFile(d.file("g") + "/run.json").find("\"world_frame\": \"enu\""), std::string::npos);
    const io::Trajectory est = io::readTum(d.file("g") + "/trajectory.tum");
    const io::Trajectory gt = io::readTum(sim + "/gt.tum");
    ASSERT_EQ(est.size(), gt.size());
    double worst = 0.0;
    for (std::size_t k = 0; k < est.size(); ++k)
        worst = std::max(worst, (est[k].T.translation() - gt[k].T.translation()).norm());
    EXPECT_LT(worst, 0.5);
    EXPECT_GT((gt.back().T.translation() - gt.front().T.translation()).norm(), 20.0);  // it drove
    // The odometry output is in the same ENU frame.
    const io::Trajectory odo = io::readTum(d.file("g") + "/odometry.tum");
    EXPECT_LT((odo.front().T.translation() - gt.front().T.translation()).norm(), 0.5);
    // Without priors the world is the first scan's frame: tens of metres from ENU.
    r = runCommand("run '" + bag + "' --topic /velodyne_points --out '" + d.file("p") + "' --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Trajectory plain = io::readTum(d.file("p") + "/trajectory.tum");
    EXPECT_GT((plain.front().T.translation() - gt.front().T.translation()).norm(), 10.0);
    // A GNSS topic needs a bag and a NavSatFix topic.
    r = runCommand("run '" + sim + "' --gnss-topic /gnss/fix --out '" + d.file("x") + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("needs a ROS bag"), std::string::npos) << r.err;
    r = runCommand("run '" + bag + "' --gnss-topic /ground_truth/odometry --out '" + d.file("x") + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("expected sensor_msgs/NavSatFix"), std::string::npos) << r.err;
    r = runCommand("run '" + bag + "' --gnss-topic /gnss/fix --origin 95,0,0 --out '" + d.file("x") + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--origin"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("x")));
}
