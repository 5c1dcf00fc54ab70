#pragma once
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/odometry/odometry.hpp"

namespace ndtslam::odometry {

// What a user would otherwise look up for a sensor: how it spins (for deskewing scans that
// carry no per-point times), the vertical-angle correction its recordings need, its range.
struct SensorPreset {
    std::string name;
    int deskew_azimuth = 0;  // OdometryConfig::deskew_azimuth: -1 clockwise seen from above
    double vertical_correction_deg = 0.0;
    double max_range = 100.0;
    int rings = 0;
    // Elevation of the lowest and highest laser (deg), for telling sensors apart.
    double lowest_deg = 0.0, highest_deg = 0.0;
};

// "kitti" (the HDL-64E as the KITTI recordings need it: 0.22 deg vertical correction),
// "hdl64e", "hdl32e", "vlp16", "os1-64". Throws Error naming --sensor for anything else.
SensorPreset sensorPreset(const std::string& name);
std::vector<std::string> sensorNames();

struct SensorGuess {
    bool found = false;
    SensorPreset preset;
    std::string evidence;  // what the guess rests on, or why there is none
};

// Guesses the sensor from one raw scan: the ring count when the scan carries rings, else the
// elevation of its lowest and highest returns (0.2 and 99.8 % quantiles), which differ between
// the HDL-64E (-24.9 .. +2 deg), HDL-32E (-30.7 .. +10.7), VLP-16 (+-15) and OS1-64 (+-16.6).
// `kitti_layout`: the folder is in the KITTI odometry layout, so an HDL-64E is KITTI's.
SensorGuess guessSensor(const PointCloud& scan, bool kitti_layout);

// Which fields the user set, so that a preset leaves them alone.
struct UserSet {
    bool deskew = false, vertical_correction = false, max_range = false;
};
void applySensorPreset(const SensorPreset& preset, const UserSet& user, OdometryConfig& config);

}  // namespace ndtslam::odometry
