#pragma once
// The PCD and PLY readers behind readPointCloud: PCL's (pcd_ply_pcl.cpp), or none in a build
// without PCL (pcd_ply_none.cpp).
#include <string>

#include "ndtslam/io/point_cloud_io.hpp"

namespace ndtslam::io {

PointCloud readPcd(const std::string& path, double stamp, ReadInfo& info);
PointCloud readPly(const std::string& path, double stamp, ReadInfo& info);

}  // namespace ndtslam::io
