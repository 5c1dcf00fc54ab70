// Readers and writers: format agreement on real data, KITTI strides, and bad input.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {
void expectSameCloud(const PointCloud& a, const PointCloud& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}
std::string errorOf(const std::string& path) {
    try {
        io::readPointCloud(path);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(IO, PlyAndPcdOfTheSameScanAgree) {
    // The same target scan published as binary PLY (small_gicp) and binary PCD (ndt_omp).
    io::ReadInfo pi, ci;
    const PointCloud ply = io::readPointCloud(dataPath("registration/small_gicp/target.ply"), {}, &pi);
    const PointCloud pcd = io::readPointCloud(dataPath("registration/ndt_omp/251370668.pcd"), {}, &ci);
    EXPECT_EQ(pi.format, "ply");
    EXPECT_EQ(ci.format, "pcd");
    EXPECT_EQ(ply.size(), 69088u);
    expectSameCloud(ply, pcd);
    EXPECT_TRUE(ply.hasIntensity());
}

TEST(IO, PcdWriteReadRoundTripInAllEncodings) {
    TempDir tmp;
    const PointCloud src = io::readPointCloud(dataPath("registration/ndt_omp/251371071.pcd"));
    for (auto fmt : {io::PcdFormat::Ascii, io::PcdFormat::Binary, io::PcdFormat::BinaryCompressed}) {
        const std::string path = tmp.file("out.pcd");
        io::writePcd(path, src, fmt);
        const PointCloud back = io::readPointCloud(path);
        ASSERT_EQ(back.size(), src.size());
        for (std::size_t i = 0; i < src.size(); i += 97) {
            ASSERT_NEAR((back.points[i] - src.points[i]).norm(), 0.0, 1e-5) << i;
            ASSERT_NEAR(back.intensity[i], src.intensity[i], 1e-4) << i;
        }
        EXPECT_EQ(listFiles(tmp.path), std::vector<std::string>{"out.pcd"});  // no temp left
    }
}

TEST(IO, StreamedPcdReadsBackThroughPclAndLeavesNothingWhenUnfinished) {
    TempDir tmp;
    const PointCloud src = io::readPointCloud(dataPath("registration/ndt_omp/251371071.pcd"));
    const std::string path = tmp.file("map.pcd");
    {
        io::PcdStreamWriter w(path);
        const std::size_t half = src.size() / 2;
        w.append(std::vector<Eigen::Vector3f>(src.points.begin(), src.points.begin() + long(half)));
        w.append({});
        w.append(std::vector<Eigen::Vector3f>(src.points.begin() + long(half), src.points.end()));
        EXPECT_TRUE(listFiles(tmp.path).empty() || listFiles(tmp.path) == std::vector<std::string>{"map.pcd.tmp"});
        EXPECT_EQ(w.finish(), src.size());
    }
    const PointCloud back = io::readPointCloud(path);  // PCL's reader (after our header check)
    ASSERT_EQ(back.size(), src.size());
    for (std::size_t i = 0; i < src.size(); ++i) ASSERT_EQ(back.points[i], src.points[i]) << i;
    EXPECT_EQ(listFiles(tmp.path), std::vector<std::string>{"map.pcd"});
    {
        io::PcdStreamWriter w(tmp.file("partial.pcd"));
        w.append(src.points);
    }  // not finished (an exception on the way): no file, no temp
    EXPECT_EQ(listFiles(tmp.path), std::vector<std::string>{"map.pcd"});
    EXPECT_THROW(io::PcdStreamWriter("/nonexistent-dir/x.pcd"), Error);
}

TEST(IO, AsciiPlyAndNaNPointsAreDroppedAndCounted) {
    TempDir tmp;
    writeFile(tmp.file("a.ply"),
              "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
              "property float z\nproperty float intensity\nend_header\n"
              "1 2 3 7\nnan 0 0 1\n4 5 6 8\n0 0 inf 1\n");
    io::ReadInfo info;
    const PointCloud c = io::readPointCloud(tmp.file("a.ply"), {}, &info);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(info.dropped_nonfinite, 2u);
    EXPECT_EQ(c.points[1], Eigen::Vector3f(4, 5, 6));
    EXPECT_EQ(c.intensity[1], 8.0f);
}

TEST(IO, AsciiPcdWithDoubleFields) {
    TempDir tmp;
    writeFile(tmp.file("d.pcd"),
              "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\n"
              "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
              "1.5 -2.25 3\n4 5 6\n");
    const PointCloud c = io::readPointCloud(tmp.file("d.pcd"));
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(c.points[0], Eigen::Vector3f(1.5f, -2.25f, 3.0f));
    EXPECT_FALSE(c.hasIntensity());
}

// Per-point time and ring, as drivers write them into PCD: Velodyne's float `time` from the
// sweep start, Hesai's absolute float64 `timestamp`, a constant field that must not be used.
TEST(IO, PcdTimeAndRingFieldsFollowTheBagReadersRules) {
    TempDir tmp;
    auto pcd = [&](const std::string& name, const std::string& fields, const std::string& size,
                   const std::string& type, const std::string& rows) {
        writeFile(tmp.file(name), "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z " + fields +
                                      "\nSIZE 4 4 4 " + size + "\nTYPE F F F " + type +
                                      "\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n" + rows);
        io::ReadInfo info;
        const PointCloud c = io::readPointCloud(tmp.file(name), {}, &info);
        return std::make_pair(c, info);
    };
    const auto [v, vi] = pcd("velodyne.pcd", "time ring", "4 2", "F U",
                             "1 0 0 0.0 5\n0 1 0 0.05 6\n-1 0 0 0.099 7\n");
    ASSERT_TRUE(v.hasTime());
    EXPECT_FLOAT_EQ(v.time[1], 0.05f);
    ASSERT_TRUE(v.hasRing());
    EXPECT_EQ(v.ring[2], 7);
    EXPECT_EQ(vi.time_field, "time");
    EXPECT_EQ(vi.ring_field, "ring");
    EXPECT_EQ(vi.time_note, "");
    // Absolute seconds (1.7e9): without a stamp, relative to the scan's first point.
    const auto [h, hi] = pcd("hesai.pcd", "timestamp ring", "8 2", "F U",
                             "1 0 0 1700000000.02 0\n0 1 0 1700000000.00 1\n-1 0 0 1700000000.08 2\n");
    ASSERT_TRUE(h.hasTime());
    EXPECT_NEAR(h.time[0], 0.02, 1e-6);
    EXPECT_NEAR(h.time[2], 0.08, 1e-6);
    // The same value on every point says nothing about the sweep: ignored, with the reason.
    const auto [c, ci] = pcd("constant.pcd", "timestamp ring", "8 2", "F U",
                             "1 0 0 1700000000.5 0\n0 1 0 1700000000.5 1\n-1 0 0 1700000000.5 2\n");
    EXPECT_FALSE(c.hasTime());
    EXPECT_TRUE(c.hasRing());
    EXPECT_EQ(ci.time_field, "");
    EXPECT_NE(ci.time_note.find("same value for every point"), std::string::npos) << ci.time_note;
    // A ring field whose values cannot be ring numbers is not kept.
    const auto [r, ri] = pcd("badring.pcd", "time ring", "4 4", "F F",
                             "1 0 0 0.0 1\n0 1 0 0.05 -3\n-1 0 0 0.09 2.5\n");
    EXPECT_FALSE(r.hasRing());
    EXPECT_EQ(ri.ring_field, "");
    // Two seconds apart: not one sweep.
    const auto [w, wi] = pcd("wide.pcd", "time ring", "4 2", "F U",
                             "1 0 0 0.0 0\n0 1 0 1.0 1\n-1 0 0 2.0 2\n");
    EXPECT_FALSE(w.hasTime());
    EXPECT_NE(wi.time_note.find("more than one sweep"), std::string::npos) << wi.time_note;
}

TEST(IO, KittiStrides) {
    // 16-byte stride (x y z intensity) from the KITTI 00 frames.
    io::ReadInfo i16;
    const PointCloud k16 = io::readPointCloud(dataPath("kitti00/000050.bin"), {}, &i16);
    EXPECT_EQ(i16.kitti_stride, 16);
    EXPECT_EQ(k16.size(), std::filesystem::file_size(dataPath("kitti00/000050.bin")) / 16);
    // 12-byte stride (x y z) from the KITTI 07 keyframes.
    io::ReadInfo i12;
    const std::string kf = dataPath("kitti07_keyframes/000000/points.bin");
    const PointCloud k12 = io::readPointCloud(kf, {}, &i12);
    EXPECT_EQ(i12.kitti_stride, 12);
    EXPECT_EQ(k12.size(), std::filesystem::file_size(kf) / 12);
    EXPECT_FALSE(k12.hasIntensity());
    // Cross-check the 12-byte reading against the raw floats.
    std::ifstream f(kf, std::ios::binary);
    float raw[6];
    f.read(reinterpret_cast<char*>(raw), sizeof raw);
    EXPECT_EQ(k12.points[1], Eigen::Vector3f(raw[3], raw[4], raw[5]));
    // Forcing a stride that does not fit is an error naming the file.
    io::ReadOptions o;
    o.kitti_stride = 16;
    if (std::filesystem::file_size(kf) % 16 != 0) {
        EXPECT_THROW(io::readPointCloud(kf, o), Error);
    }
}

TEST(IO, KittiAmbiguousSizeUsesIntensityCheck) {
    // 48 bytes fits both strides. Written as 3 points x,y,z,i with i in [0, 1]: stride 16.
    TempDir tmp;
    const float a[12] = {1, 2, 3, 0.5f, -4, 5, -6, 0.25f, 7, -8, 9, 1.0f};
    writeFile(tmp.file("a.bin"), std::string(reinterpret_cast<const char*>(a), sizeof a));
    io::ReadInfo info;
    EXPECT_EQ(io::readPointCloud(tmp.file("a.bin"), {}, &info).size(), 3u);
    EXPECT_EQ(info.kitti_stride, 16);
    // The same bytes as 4 points x,y,z (negative 4th floats): stride 12.
    const float b[12] = {1, 2, 3, -4, 5, -6, 7, -8, 9, -1, -2, -3};
    writeFile(tmp.file("b.bin"), std::string(reinterpret_cast<const char*>(b), sizeof b));
    EXPECT_EQ(io::readPointCloud(tmp.file("b.bin"), {}, &info).size(), 4u);
    EXPECT_EQ(info.kitti_stride, 12);
}

TEST(IO, BadInputsNameTheFileAndTheProblem) {
    TempDir tmp;
    EXPECT_NE(errorOf(tmp.file("missing.pcd")).find("missing.pcd: no such file"), std::string::npos);
    EXPECT_NE(errorOf(tmp.path + "/").find("unknown point-cloud extension"), std::string::npos);
    writeFile(tmp.file("x.xyz"), "1 2 3\n");
    EXPECT_NE(errorOf(tmp.file("x.xyz")).find("unknown point-cloud extension '.xyz'"), std::string::npos);
    writeFile(tmp.file("empty.bin"), "");
    EXPECT_NE(errorOf(tmp.file("empty.bin")).find("empty.bin: empty file"), std::string::npos);
    writeFile(tmp.file("odd.bin"), std::string(13, '\0'));
    EXPECT_NE(errorOf(tmp.file("odd.bin")).find("truncated"), std::string::npos);
    writeFile(tmp.file("junk.pcd"), "this is not a pcd file\n");
    EXPECT_NE(errorOf(tmp.file("junk.pcd")).find("junk.pcd: "), std::string::npos);
    writeFile(tmp.file("junk.ply"), "not a ply\n");
    EXPECT_NE(errorOf(tmp.file("junk.ply")).find("junk.ply: not a PLY"), std::string::npos);
    std::filesystem::create_directory(tmp.file("dir.pcd"));
    EXPECT_NE(errorOf(tmp.file("dir.pcd")).find("is a directory"), std::string::npos);
    // A binary PCD cut in the middle of its data.
    std::ifstream in(dataPath("registration/ndt_omp/251370668.pcd"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    writeFile(tmp.file("cut.pcd"), bytes.substr(0, bytes.size() / 2));
    EXPECT_NE(errorOf(tmp.file("cut.pcd")).find("cut.pcd: "), std::string::npos);
    // All-NaN scan: no finite points.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float n4[4] = {nan, nan, nan, 0};
    writeFile(tmp.file("nan.bin"), std::string(reinterpret_cast<const char*>(n4), 16));
    io::ReadOptions o;
    o.kitti_stride = 16;
    try {
        io::readPointCloud(tmp.file("nan.bin"), o);
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no finite points"), std::string::npos);
    }
}

TEST(IO, WriteToUnwritablePlaceFailsCleanly) {
    PointCloud c;
    c.points = {{1, 2, 3}};
    EXPECT_THROW(io::writePcd("/nonexistent-dir/x.pcd", c), Error);
}

// One file written atomically: its content in place, replacing an older one, and nothing
// left beside it; its folder made when missing; a path that names a folder, or a folder that
// cannot be made (in /proc), is an error.
TEST(IO, AFileWrittenAtomicallyIsWholeAndAlone) {
    TempDir d;
    io::writeFileAtomically(d.file("a.txt"), "old");
    io::writeFileAtomically(d.file("a.txt"), "new\n");
    EXPECT_EQ(readFile(d.file("a.txt")), "new\n");
    std::size_t entries = 0;
    for (const auto& e : std::filesystem::directory_iterator(d.path)) entries += e.is_regular_file() ? 1 : 0;
    EXPECT_EQ(entries, 1u);
    try {
        io::writeFileAtomically(d.path + "/", "x");
        FAIL() << "a folder was taken for a file";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("names a folder"), std::string::npos) << e.what();
    }
    io::writeFileAtomically(d.file("sub/b.txt"), "b");
    EXPECT_EQ(readFile(d.file("sub/b.txt")), "b");
    EXPECT_THROW(io::writeFileAtomically("/proc/ndtslam-test/x.txt", "x"), Error);
}

TEST(IO, CsvColumnsAreFoundByNameAndEveryValueIsAFiniteNumber) {
    TempDir dir;
    auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir.path + "/" + name) << text;
        return dir.path + "/" + name;
    };
    const std::string good = write("good.csv", "error_3d_m,x,t\n0.5,9,1\n\n0.25 ,9,2\r\n");
    const auto cols = io::readCsvColumns(good, {"t", "error_3d_m"}, {"rpe_rot_deg", "x"});
    EXPECT_EQ(cols.at("t"), (std::vector<double>{1.0, 2.0}));
    EXPECT_EQ(cols.at("error_3d_m"), (std::vector<double>{0.5, 0.25}));
    EXPECT_EQ(cols.count("rpe_rot_deg"), 0u);  // optional and absent: left out
    EXPECT_EQ(cols.at("x").size(), 2u);
    auto problem = [&](const std::string& text) {
        const std::string path = write("bad.csv", text);
        try {
            io::readCsvColumns(path, {"t", "error_3d_m"});
        } catch (const Error& e) {
            EXPECT_EQ(e.where(), path);
            return e.problem();
        }
        return std::string("read");
    };
    EXPECT_EQ(problem("t,error_3d_m\n1,nan\n"), "line 2, column error_3d_m: not a finite number ('nan')");
    EXPECT_EQ(problem("t,error_3d_m\n1,inf\n"), "line 2, column error_3d_m: not a finite number ('inf')");
    EXPECT_EQ(problem("t,error_3d_m\n1,0.5m\n"), "line 2, column error_3d_m: not a finite number ('0.5m')");
    EXPECT_EQ(problem("t,error_3d_m\n1,2\n3\n"), "line 3 is short");
    EXPECT_EQ(problem("t,x\n1,2\n"), "has no column 'error_3d_m'");
    EXPECT_EQ(problem(""), "is empty");
}
