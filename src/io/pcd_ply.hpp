#pragma once
// The PCD and PLY readers behind readPointCloud: PCL's (pcd_ply_pcl.cpp), or none in a build
// without PCL (pcd_ply_none.cpp).
#include <string>

#include "ndtslam/io/point_cloud_io.hpp"

namespace ndtslam::io {

// Throw Error naming the file for a header or data that cannot be read safely (pcd_ply_check.cpp).
void checkPcd(const std::string& path);
void checkPly(const std::string& path);

PointCloud readPcd(const std::string& path, double stamp, ReadInfo& info);
PointCloud readPly(const std::string& path, double stamp, ReadInfo& info);

}  // namespace ndtslam::io
