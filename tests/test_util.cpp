#include "test_util.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/point_cloud_io.hpp"

namespace ndtslam::test {

namespace fs = std::filesystem;

std::string dataPath(const std::string& relative) {
    return std::string(NDTSLAM_TEST_DATA) + "/" + relative;
}
std::string binaryPath() { return NDTSLAM_BINARY; }

Eigen::Isometry3d readMatrix4(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cannot open " + path);
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) f >> M(r, c);
    if (!f) throw std::runtime_error("bad matrix in " + path);
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
}

namespace {
// Line `index` of a KITTI poses file (3x4 row-major) or of calib.txt's "Tr:" line.
Eigen::Isometry3d parse3x4(std::istringstream& ss) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) ss >> T.matrix()(r, c);
    return T;
}
Eigen::Isometry3d kittiPose(const std::string& path, int index) {
    std::ifstream f(path);
    std::string line;
    for (int i = 0; std::getline(f, line); ++i) {
        if (i != index) continue;
        std::istringstream ss(line);
        return parse3x4(ss);
    }
    throw std::runtime_error("no pose " + std::to_string(index) + " in " + path);
}
Eigen::Isometry3d kittiTr(const std::string& path) {
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("Tr:", 0) != 0) continue;
        std::istringstream ss(line.substr(3));
        return parse3x4(ss);
    }
    throw std::runtime_error("no Tr in " + path);
}
}  // namespace

std::vector<Eigen::Isometry3d> kitti07Poses() {
    std::vector<Eigen::Isometry3d> poses;
    std::ifstream f(dataPath("kitti07_keyframes/graph.txt"));
    std::string id;
    double x, y, z, qx, qy, qz, qw;
    while (f >> id >> x >> y >> z >> qx >> qy >> qz >> qw) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
        T.translation() = Eigen::Vector3d(x, y, z);
        poses.push_back(T);
    }
    return poses;
}

ScanPair loadPair(const std::string& name) {
    ScanPair p;
    p.name = name;
    if (name == "small_gicp") {
        p.voxel = 0.1;
        p.source = voxelDownsample(io::readPointCloud(dataPath("registration/small_gicp/source.ply")), p.voxel);
        p.target = voxelDownsample(io::readPointCloud(dataPath("registration/small_gicp/target.ply")), p.voxel);
        p.T_target_source = readMatrix4(dataPath("registration/small_gicp/T_target_source.txt"));
        return p;
    }
    if (name.rfind("kitti07_", 0) == 0) {  // "kitti07_S_T": keyframes S -> T, graph.txt poses
        const int s = name[8] - '0', t = name[10] - '0';
        auto kf = [](int i) {
            return dataPath("kitti07_keyframes/00000" + std::to_string(i) + "/points.bin");
        };
        const std::vector<Eigen::Isometry3d> poses = kitti07Poses();
        p.source = io::readPointCloud(kf(s));
        p.target = io::readPointCloud(kf(t));
        p.T_target_source = poses.at(std::size_t(t)).inverse() * poses.at(std::size_t(s));
        return p;
    }
    int s = -1, t = -1;
    if (name == "kitti00_51_50") s = 51, t = 50;
    if (name == "kitti00_50_49") s = 50, t = 49;
    if (s < 0) throw std::runtime_error("unknown pair " + name);
    auto bin = [](int i) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "kitti00/%06d.bin", i);
        return dataPath(buf);
    };
    p.voxel = 0.2;
    p.source = io::readPointCloud(bin(s));
    p.target = io::readPointCloud(bin(t));
    const Eigen::Isometry3d Tr = kittiTr(dataPath("kitti00/calib.txt"));
    const Eigen::Isometry3d Ps = kittiPose(dataPath("kitti00/poses.txt"), s);
    const Eigen::Isometry3d Pt = kittiPose(dataPath("kitti00/poses.txt"), t);
    // LiDAR-frame poses T_i = Tr^-1 P_i Tr, so T_target_source = T_t^-1 T_s.
    p.T_target_source = (Tr.inverse() * Pt * Tr).inverse() * (Tr.inverse() * Ps * Tr);
    return p;
}

Eigen::Isometry3d perturbation(double trans, double rot_deg, int variant) {
    std::mt19937 rng(1234 + variant);
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Vector3d dt(n(rng), n(rng), n(rng) * 0.3);
    Eigen::Vector3d dw(n(rng) * 0.2, n(rng) * 0.2, n(rng));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = dt.normalized() * trans;
    T.linear() = expSO3(dw.normalized() * deg2rad(rot_deg));
    return T;
}

TempDir::TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ndtslam-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
}
TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
}

CommandResult runCommand(const std::string& args) {
    TempDir tmp;
    const std::string cmd = "'" + binaryPath() + "' " + args + " >'" + tmp.file("out") +
                            "' 2>'" + tmp.file("err") + "'";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    auto slurp = [](const std::string& p) {
        std::ifstream f(p);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    };
    r.out = slurp(tmp.file("out"));
    r.err = slurp(tmp.file("err"));
    return r;
}

std::vector<std::string> listFiles(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<std::string> splitCsv(const std::string& line) { return io::splitCsvLine(line); }

std::string readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void writeFile(const std::string& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
}

}  // namespace ndtslam::test
