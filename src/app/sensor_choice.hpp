#pragma once
#include <set>
#include <string>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/odometry/sensor.hpp"

namespace ndtslam::app {

struct SensorChoice {
    std::string preset = "none";  // the preset applied, or "none"
    std::string evidence;         // why: named by the user, or what the guess saw
    std::string warning;          // non-empty when nothing could be told
};

// `--sensor NAME`: "none", a preset (odometry::sensorNames), or "auto": guessed from the first
// scan in default mode (paper mode is the paper's pipeline: no preset unless one is named).
// Fields the user set (flags or the YAML file) are left alone.
SensorChoice chooseSensor(const std::string& name, const PointCloud& first_scan,
                          bool kitti_layout, const odometry::UserSet& user,
                          odometry::OdometryConfig& config);

// The top-level keys the YAML file at `path` sets (none for "").
std::set<std::string> yamlKeys(const std::string& path);

}  // namespace ndtslam::app
