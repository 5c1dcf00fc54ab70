// Hostile inputs: files that lie, break off or hold garbage, and options out of range,
// against every command. Each must exit 2 with one line on stderr that names the file or the
// option, and leave no output behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "test_util.hpp"

using namespace ndtslam::test;
namespace fs = std::filesystem;

namespace {

std::string binFloats(const std::vector<float>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

std::string pcdHeader(const std::string& data, std::size_t points) {
    return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
           std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) +
           "\nDATA " + data + "\n";
}

struct Case {
    std::string args;    // after the binary; OUT stands for a fresh output folder
    std::string needle;  // must appear in the one error line
};

}  // namespace

TEST(Hostile, EveryCaseExitsTwoWithOneLineNamingTheProblemAndNoOutput) {
    TempDir d;
    const std::string good = dataPath("kitti00/000050.bin");
    auto F = [&](const std::string& n) { return d.file(n); };
    // Point clouds that lie or break off.
    writeFile(F("empty.pcd"), "");
    writeFile(F("trunc.pcd"), pcdHeader("binary", 1000) + binFloats({1, 2, 3, 4, 5, 6}));
    writeFile(F("huge.pcd"), pcdHeader("binary", 4000000000u) + binFloats({1, 2, 3}));
    writeFile(F("ascii_bad.pcd"), pcdHeader("ascii", 2) + "1 2 3\n4 five 6\n");
    writeFile(F("nan.pcd"), pcdHeader("ascii", 2) + "nan nan nan\ninf 1 2\n");
    writeFile(F("nohdr.pcd"), "hello world\n");
    writeFile(F("junk.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 99999999\nproperty float x\nend_header\n");
    writeFile(F("notply.ply"), "this is not a ply file\n");
    writeFile(F("odd.bin"), std::string(7, '\0'));
    writeFile(F("nan.bin"), binFloats({NAN, NAN, NAN, 0, NAN, NAN, NAN, 0}));
    writeFile(F("one.bin"), binFloats({5, 0, 0, 0}));
    writeFile(F("cloud.xyz"), "1 2 3\n");
    writeFile(F("zero.bin"), "");
    // Trajectories.
    writeFile(F("gt.tum"), "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
    writeFile(F("short.tum"), "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 1\n");
    writeFile(F("nan.tum"), "0 0 0 0 0 0 0 1\n1 nan 0 0 0 0 0 1\n");
    writeFile(F("dup.tum"), "0 0 0 0 0 0 0 1\n0 1 0 0 0 0 0 1\n");
    writeFile(F("back.tum"), "1 0 0 0 0 0 0 1\n0 1 0 0 0 0 0 1\n");
    writeFile(F("zeroq.tum"), "0 0 0 0 0 0 0 0\n1 1 0 0 0 0 0 0\n");
    writeFile(F("later.tum"), "100 0 0 0 0 0 0 1\n101 1 0 0 0 0 0 1\n");
    writeFile(F("empty.tum"), "");
    writeFile(F("kitti_short.txt"), "1 0 0 0 0 1 0 0 0 0 1\n");
    writeFile(F("gnss.csv"), "0,200.0,114.1,10\n1,22.3,114.1,10\n");
    writeFile(F("gnss_txt.csv"), "time,lat,lon,h\n0,22.3,114.1,10\n1,abc,114.1,10\n");
    // Configs.
    writeFile(F("bad.yaml"), "voxel: [1, 2\n");
    writeFile(F("unknown.yaml"), "voxels: 0.2\n");
    writeFile(F("type.yaml"), "odometry: {voxel: abc}\n");
    writeFile(F("neg.yaml"), "odometry: {voxel: -1}\n");
    writeFile(F("ground.yaml"), "odometry: {ground: {cell: 0}}\n");
    writeFile(F("coarse.yaml"), "odometry: {coarse_stride: 0}\n");
    writeFile(F("ndtground.yaml"), "odometry: {ground: {ndt_ground_band: -0.1}}\n");
    // Buildings.
    writeFile(F("junk.geojson"), "{ not json");
    writeFile(F("noheight.geojson"), R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},)"
                                     R"("geometry":{"type":"Polygon","coordinates":[[[114,22],[114.001,22],[114.001,22.001],[114,22]]]}}]})");
    writeFile(F("emptylayer.geojson"), R"({"type":"FeatureCollection","features":[]})");
    writeFile(F("points.geojson"), R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{"height":5},)"
                                   R"("geometry":{"type":"Point","coordinates":[114,22]}}]})");
    writeFile(F("bad.cityjson"), R"({"type":"CityJSON","version":"1.1","CityObjects":{}})");
    // Sequences.
    fs::create_directories(F("seq_empty"));
    fs::create_directories(F("seq_corrupt/velodyne"));
    writeFile(F("seq_corrupt/velodyne/000000.bin"), std::string(5, 'x'));
    fs::create_directories(F("seq_times/velodyne"));
    for (const char* n : {"000000.bin", "000001.bin", "000002.bin"}) fs::copy_file(good, F("seq_times/velodyne/") + n);
    writeFile(F("seq_times/times.txt"), "0.0\n0.2\n0.1\n");
    fs::create_directories(F("seq_dup/velodyne"));
    for (const char* n : {"000000.bin", "000001.bin"}) fs::copy_file(good, F("seq_dup/velodyne/") + n);
    writeFile(F("seq_dup/times.txt"), "0.5\n0.5\n");
    fs::create_directories(F("seq_count/velodyne"));
    for (const char* n : {"000000.bin", "000001.bin"}) fs::copy_file(good, F("seq_count/velodyne/") + n);
    writeFile(F("seq_count/times.txt"), "0.0\n");
    fs::create_directories(F("seq_tiny/velodyne"));
    writeFile(F("seq_tiny/velodyne/000000.bin"), binFloats({5, 0, 0, 0, 6, 1, 0, 0}));
    writeFile(F("seq_tiny/velodyne/000001.bin"), binFloats({5, 0, 0, 0, 6, 1, 0, 0}));
    writeFile(F("afile"), "x");
    // Calibration inputs.
    fs::create_directories(F("run_norel"));
    fs::create_directories(F("eval_ok"));
    writeFile(F("eval_ok/errors.csv"), "t,error_3d_m\n0,1\n");
    fs::create_directories(F("run_badjson"));
    writeFile(F("run_badjson/run.json"), R"({"config": {"odometry": {"paper": {"C_t": "x"}}}})");
    writeFile(F("run_badjson/reliability.csv"), "t,U_t,U_N,U,reliability_m,radius95_m,distance_m\n0,1,1,1,1,1,1\n");
    fs::create_directories(F("eval_list"));
    writeFile(F("eval_list/summary.json"), "[1, 2]");

    const std::string reg = "register " + good + " " + good;
    const std::string ev = "eval --estimate " + F("gt.tum") + " --gt " + F("gt.tum") + " --out OUT";
    const std::string sky = "skyplot --buildings " + dataPath("buildings/Rotterdam_3-20-DELFSHAVEN.cityjson_v0.2.json");
    const std::vector<Case> cases = {
        // register: files
        {"register " + F("none.pcd") + " " + good, "none.pcd"},
        {"register " + F("empty.pcd") + " " + good, "empty.pcd"},
        {"register " + F("trunc.pcd") + " " + good, "trunc.pcd"},
        {"register " + F("huge.pcd") + " " + good, "huge.pcd"},
        {"register " + F("ascii_bad.pcd") + " " + good, "ascii_bad.pcd"},
        {"register " + F("nan.pcd") + " " + good, "nan.pcd"},
        {"register " + F("nohdr.pcd") + " " + good, "nohdr.pcd"},
        {"register " + F("junk.ply") + " " + good, "junk.ply"},
        {"register " + F("notply.ply") + " " + good, "notply.ply"},
        {"register " + F("odd.bin") + " " + good, "odd.bin"},
        {"register " + F("nan.bin") + " " + good, "nan.bin"},
        {"register " + F("zero.bin") + " " + good, "zero.bin"},
        {"register " + F("cloud.xyz") + " " + good, "cloud.xyz"},
        {"register " + good + " " + F("one.bin"), "one.bin"},
        // register: options
        {reg + " --resolution 0", "--resolution"},
        {reg + " --resolution 2,-1", "--resolution"},
        {reg + " --guess 1,2,3,4,5", "--guess"},
        {reg + " --guess 1,2,3,a,5,6", "--guess"},
        {reg + " --gt " + F("none.txt"), "none.txt"},
        {reg + " --epsilon -1", "--epsilon"},
        // run
        {"run " + F("seq_empty") + " --out OUT", "seq_empty"},
        {"run " + F("seq_corrupt") + " --out OUT", "000000.bin"},
        {"run " + F("seq_times") + " --out OUT", "times.txt"},
        {"run " + F("seq_dup") + " --out OUT", "times.txt"},
        {"run " + F("seq_count") + " --out OUT", "times.txt"},
        {"run " + F("seq_tiny") + " --out OUT", "fewer than 10 points"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("none.yaml") + " --out OUT", "none.yaml"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("bad.yaml") + " --out OUT", "bad.yaml"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("unknown.yaml") + " --out OUT", "voxels"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("type.yaml") + " --out OUT", "odometry.voxel"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("neg.yaml") + " --out OUT", "odometry.voxel"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("ground.yaml") + " --out OUT", "odometry.ground.cell"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("coarse.yaml") + " --out OUT", "coarse_stride"},
        {"run " + dataPath("kitti00/seq") + " --config " + F("ndtground.yaml") + " --out OUT", "ndt_ground_band"},
        {"run " + dataPath("kitti00/seq") + " --count 0 --out OUT", "--count"},
        {"run " + dataPath("kitti00/seq") + " --threads -1 --out OUT", "--threads"},
        {"run " + dataPath("kitti00/seq") + " --traffic-radius -5 --out OUT", "--traffic-radius"},
        {"run " + dataPath("kitti00/seq") + " --edge-model magic --out OUT", "magic"},
        {"run " + dataPath("kitti00/seq") + " --count 3 --out " + F("afile"), "afile"},
        // eval
        {"eval --estimate " + F("short.tum") + " --gt " + F("gt.tum") + " --out OUT", "short.tum"},
        {"eval --estimate " + F("nan.tum") + " --gt " + F("gt.tum") + " --out OUT", "nan.tum"},
        {"eval --estimate " + F("dup.tum") + " --gt " + F("gt.tum") + " --out OUT", "dup.tum"},
        {"eval --estimate " + F("zeroq.tum") + " --gt " + F("gt.tum") + " --out OUT", "zeroq.tum"},
        {"eval --estimate " + F("empty.tum") + " --gt " + F("gt.tum") + " --out OUT", "empty.tum"},
        {"eval --estimate " + F("later.tum") + " --gt " + F("gt.tum") + " --out OUT", "overlap"},
        {"eval --estimate " + F("gt.tum") + " --gt " + F("back.tum") + " --out OUT", "back.tum"},
        {"eval --estimate " + F("gt.tum") + " --gt " + F("kitti_short.txt") + " --gt-format kitti --out OUT", "kitti_short.txt"},
        {"eval --estimate " + F("gt.tum") + " --gt " + F("gnss.csv") + " --gt-format gnss-csv --gt-columns time=0,lat=1,lon=2,h=3 --out OUT", "gnss.csv"},
        {"eval --estimate " + F("gt.tum") + " --gt " + F("gnss_txt.csv") + " --gt-format gnss-csv --gt-columns time=0,lat=1,lon=2,h=3 --out OUT", "gnss_txt.csv"},
        {"eval --estimate " + F("gt.tum") + " --gt " + F("gnss.csv") + " --gt-format gnss-csv --gt-columns when=0 --out OUT", "when"},
        {ev + " --max-dt -1", "--max-dt"},
        {ev + " --at somewhere", "--at"},
        {ev + " --extrinsic 1,2,3", "--extrinsic"},
        {ev + " --reliability " + F("none.csv"), "none.csv"},
        {ev + " --origin 22,114", "--origin"},
        // skyplot
        {"skyplot --buildings " + F("none.geojson") + " --at 0,0,0 --out OUT", "none.geojson"},
        {"skyplot --buildings " + F("junk.geojson") + " --at 0,0,0 --out OUT", "junk.geojson"},
        {"skyplot --buildings " + F("noheight.geojson") + " --at 0,0,0 --out OUT", "noheight.geojson"},
        {"skyplot --buildings " + F("emptylayer.geojson") + " --at 0,0,0 --out OUT", "emptylayer.geojson"},
        {"skyplot --buildings " + F("points.geojson") + " --at 0,0,0 --out OUT", "points.geojson"},
        {"skyplot --buildings " + F("bad.cityjson") + " --at 0,0,0 --out OUT", "bad.cityjson"},
        {sky + " --at 1,2 --out OUT", "--at"},
        {sky + " --trajectory " + F("none.tum") + " --out OUT", "none.tum"},
        {sky + " --at 0,0,0 --crs EPSG:999999 --out OUT", "EPSG:999999"},
        {sky + " --at 0,0,0 --step 0 --out OUT", "--step"},
        // simulate, calibrate, demo, info
        {"simulate --scenario exp1-sparse-normal --duration 0 --out OUT", "--duration"},
        {"simulate --scenario exp1-sparse-normal --duration 5000 --out OUT", "--duration"},
        {"calibrate --pair " + F("run_norel") + " --out OUT/m.yaml", "--pair"},
        {"calibrate --pair " + F("run_norel") + "," + F("eval_ok") + " --out OUT/m.yaml", "reliability.csv"},
        {"calibrate --pair " + F("run_norel") + "," + F("eval_ok") + " --target 1.5 --out OUT/m.yaml", "--target"},
        {"calibrate --pair " + F("run_badjson") + "," + F("eval_ok") + " --out OUT/m.yaml", "'C_t' is not a number"},
        {"eval --compare " + F("eval_list"), "eval_list/summary.json: not an eval summary"},
        {"demo --jobs 0 --out OUT", "--jobs"},
        {"info " + F("none"), "none"},
        {"info " + F("trunc.pcd"), "trunc.pcd"},
    };
    ASSERT_GE(cases.size(), 50u);
    // The inputs' folder, without the cases' own output folders: a case may add nothing to it
    // (a partial or staged file named after an input or an --out that is a file).
    auto inputsFolder = [&] {
        std::vector<std::string> names;
        for (const std::string& n : listFiles(d.path))
            if (n.rfind("out", 0) != 0) names.push_back(n);
        return names;
    };
    int k = 0;
    for (Case c : cases) {
        const std::vector<std::string> before = inputsFolder();
        const std::string out = d.file("out" + std::to_string(k++));
        for (std::size_t at = c.args.find("OUT"); at != std::string::npos; at = c.args.find("OUT"))
            c.args.replace(at, 3, out);
        const CommandResult r = runCommand(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
        // One error line (warnings about the input may come before it).
        std::size_t errors = 0;
        for (std::size_t at = 0; at < r.err.size();) {
            const std::size_t end = std::min(r.err.find('\n', at), r.err.size());
            errors += r.err.compare(at, 17, "ndtslam: warning:") != 0 ? 1 : 0;
            at = end + 1;
        }
        EXPECT_EQ(errors, 1u) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n -> " << r.err;
        EXPECT_EQ(r.err.find("internal error"), std::string::npos) << c.args << "\n" << r.err;
        // No output, not even a half-written one, in its --out or beside its inputs.
        EXPECT_TRUE(!fs::exists(out) || listFiles(out).empty()) << c.args;
        EXPECT_EQ(inputsFolder(), before) << c.args;
    }
    // The case whose --out is an existing file leaves the file as it was.
    EXPECT_EQ(readFile(F("afile")), "x");
}

// What the system, not the file's content, does to a run: a full disk (a file size limit of
// 64 KiB, below map.pcd's size), a 20 GiB sparse file given as a scan, symbolic link loops and
// dangling links among the scans, and an output folder that cannot be made. Each is one line
// naming the path, exit 2, and nothing left behind.
TEST(Hostile, FullDiskSparseFilesLinkLoopsAndUnwritableFolders) {
    TempDir d;
    const std::string seq = dataPath("kitti00/seq");
    // dash's ulimit -f counts 512-byte blocks.
    const std::string full = "ulimit -f 128; exec '" + binaryPath() + "' run '" + seq + "' --count 5 --quiet --out '" +
                             d.file("full") + "' 2> '" + d.file("full.err") + "'";
    const int status = std::system(full.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << readFile(d.file("full.err"));
    EXPECT_NE(readFile(d.file("full.err")).find("disk full"), std::string::npos) << readFile(d.file("full.err"));
    EXPECT_FALSE(fs::exists(d.file("full")));

    fs::create_directories(d.file("sparse"));
    { std::ofstream(d.file("sparse/000000.bin")); }
    fs::resize_file(d.file("sparse/000000.bin"), std::uintmax_t(20) << 30);  // no blocks on disk
    fs::create_directories(d.file("loop"));
    fs::copy_file(seq + "/velodyne/000000.bin", d.file("loop/000000.bin"));
    fs::create_symlink("000002.bin", d.file("loop/000001.bin"));
    fs::create_symlink("000001.bin", d.file("loop/000002.bin"));
    fs::create_directories(d.file("dangling"));
    fs::copy_file(seq + "/velodyne/000000.bin", d.file("dangling/000000.bin"));
    fs::create_symlink("nowhere.bin", d.file("dangling/000001.bin"));
    struct Case {
        std::string args, needle;
    };
    const std::vector<Case> cases = {
        {"info '" + d.file("sparse/000000.bin") + "'", "000000.bin: 20480 MiB: larger than a point-cloud file may be"},
        {"run '" + d.file("sparse") + "' --out '" + d.file("o1") + "'", "000000.bin: 20480 MiB"},
        {"register '" + d.file("sparse/000000.bin") + "' '" + seq + "/velodyne/000000.bin'", "20480 MiB"},
        {"run '" + d.file("loop") + "' --out '" + d.file("o2") + "'", "000001.bin: cannot be read: Too many levels"},
        {"run '" + d.file("dangling") + "' --out '" + d.file("o3") + "'", "000001.bin: cannot be read: No such file"},
        {"run '" + seq + "' --count 3 --out /proc/ndtslam-out", "/proc/ndtslam-out: cannot create output folder"},
    };
    for (const Case& c : cases) {
        const CommandResult r = runCommand(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    for (const char* o : {"o1", "o2", "o3"}) EXPECT_FALSE(fs::exists(d.file(o))) << o;
}
