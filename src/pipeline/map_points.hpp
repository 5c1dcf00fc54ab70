#pragma once
// The map's points from the keyframes, shared by the outputs and the live Pipeline.
#include "ndtslam/graph/slam.hpp"

namespace ndtslam::pipeline {

// The keyframe scans of `slam` at their graph poses moved into `world`, as voxel centroids.
PointCloud keyframeMap(const graph::Slam& slam, const Eigen::Isometry3d& world, double voxel);

}  // namespace ndtslam::pipeline
