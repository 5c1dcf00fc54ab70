#pragma once
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace ndtslam::io {

struct StampedPose {
    double t = 0.0;  // s
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // T_world_sensor
};
using Trajectory = std::vector<StampedPose>;

// TUM: "t x y z qx qy qz qw" per line, '#' comments. Times must increase strictly.
Trajectory readTum(const std::string& path);
// One TUM line ("t x y z qx qy qz qw\n", 9 decimals) and one KITTI line (3x4 row-major).
std::string tumLine(double t, const Eigen::Isometry3d& T);
std::string kittiLine(const Eigen::Isometry3d& T);

// Writes TUM through a temporary file renamed into place.
void writeTum(const std::string& path, const Trajectory& trajectory);

// KITTI poses: 12 numbers a line (3x4 row-major T_world_cam0). With `calib` (a KITTI
// calib.txt with a "Tr:" line) poses are moved into the LiDAR frame: T = Tr^-1 P Tr. Times
// from `times` (one per line) or, when empty, 0.1 s apart.
Trajectory readKittiPoses(const std::string& path, const std::string& calib = "",
                          const std::string& times = "");

// Splits a text line on whitespace, commas, tabs and semicolons into numbers; false when a
// token is not a finite number (shared by the text readers).
bool parseNumberLine(const std::string& line, std::vector<double>& out);

// Throws Error naming the file when times do not increase strictly.
void checkMonotonic(const std::string& path, const Trajectory& trajectory);

}  // namespace ndtslam::io
