#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::test {

std::string dataPath(const std::string& relative);  // under tests/data
std::string binaryPath();                           // the ndtslam executable

// 4x4 matrix (16 numbers, row-major) from a text file.
Eigen::Isometry3d readMatrix4(const std::string& path);

// A real scan pair with its ground truth T_target_source.
struct ScanPair {
    std::string name;
    PointCloud source, target;
    Eigen::Isometry3d T_target_source;
    double voxel = 0.0;  // downsampling already applied
};
// "small_gicp" (outdoor Velodyne pair, 0.1 m voxel), "kitti00_51_50", "kitti00_50_49"
// (0.2 m voxel files; GT from KITTI poses moved into the LiDAR frame with Tr), "kitti07_S_T"
// (KITTI 07 keyframes S -> T, reference poses from graph.txt).
ScanPair loadPair(const std::string& name);

// Poses of the five KITTI 07 keyframes (graph.txt: world_T_lidar).
std::vector<Eigen::Isometry3d> kitti07Poses();

// Pose perturbation by `trans` metres and `rot_deg` degrees along fixed unit directions.
Eigen::Isometry3d perturbation(double trans, double rot_deg, int variant);

// Temporary directory removed on destruction.
struct TempDir {
    TempDir();
    ~TempDir();
    std::string path;
    std::string file(const std::string& name) const { return path + "/" + name; }
};

// Runs a shell command; returns its exit code and captures stdout (and stderr separately).
struct CommandResult {
    int exit_code = -1;
    std::string out, err;
};
CommandResult runCommand(const std::string& args);  // args appended to the ndtslam binary

std::vector<std::string> listFiles(const std::string& dir);
std::vector<std::string> splitCsv(const std::string& line);  // fields between commas
void writeFile(const std::string& path, const std::string& bytes);
std::string readFile(const std::string& path);  // whole file, "" when missing

}  // namespace ndtslam::test
