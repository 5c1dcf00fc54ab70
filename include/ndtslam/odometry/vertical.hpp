#pragma once
// Ground-truth-free evidence about the height of a trajectory. A car does not leave its road:
// the motion from one scan to the next lies in the plane of the road under it. A pose whose
// height drifts against its rotation (the ground term or NDT moving z while pitch stays)
// climbs out of the road that its own scan sees.
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::odometry {

struct RoadConfig {
    double min_range = 3.0, max_range = 20.0;  // m, horizontal, around the sensor
    double cell = 2.0;   // m: columns whose lowest points are taken as road
    double band = 0.15;  // m: a column's road points lie this close above its lowest
    // At most this many scan points are looked at (an even stride): a full-resolution 64-ring
    // scan holds 120k, and the plane needs a few hundred.
    std::size_t max_points = 15000;
    int min_points = 200;
};

// The scan's road points (sensor frame, with their per-point fields): within the ring of
// `config`, the lowest of each column and those up to `band` above; an even stride keeps at
// most max_points of the scan's points in view.
PointCloud roadPoints(const PointCloud& scan, const RoadConfig& config = {});

// The unit normal (z > 0) of the road plane under the sensor, in the sensor frame: a least-
// squares plane through the lowest points of each column, refitted without points more than
// 10 cm off. Empty when fewer than min_points road points are found.
std::optional<Eigen::Vector3d> roadNormal(const PointCloud& scan, const RoadConfig& config = {});

// The common elevation error of the sensor's lasers, from the road points (roadPoints, in
// each sensor's frame at its pose) of two scans of one drive a few metres apart. Every
// elevation e too low puts a road point r metres out r tan(e) too low, so one piece of road
// seen from two places differs in height by tan(e) times the difference of its two ranges. A
// plane takes up the poses' relative height, roll and pitch errors, and the road's own shape
// cancels. The result, in degrees, is what to add to every elevation (`--vertical-correction`);
// take the median over many pairs. Empty when the scans share fewer than min_cells 1 m cells
// of road, or their ranges to those cells barely differ (a turn on the spot).
std::optional<double> elevationErrorFromPair(const PointCloud& road_a, const Eigen::Isometry3d& T_world_a,
                                             const PointCloud& road_b, const Eigen::Isometry3d& T_world_b,
                                             std::size_t min_cells = 50);

// The road's ring for elevationErrorFromPair: out to 30 m, where a 0.1 deg error is 5 cm.
inline RoadConfig elevationRoadConfig() {
    RoadConfig c;
    c.max_range = 30.0;
    return c;
}

// The median and quartiles of many pairs' elevation errors.
struct ElevationError {
    std::size_t pairs = 0;
    double median_deg = 0.0, p25_deg = 0.0, p75_deg = 0.0;
};
ElevationError summarizeElevationError(std::vector<double> samples_deg);

// The rotation without yaw that turns `normal` into +z (the first scan's road as level).
Eigen::Matrix3d levelRotation(const Eigen::Vector3d& normal);

struct VerticalConsistency {
    std::size_t scans = 0;          // steps with a road normal on both ends that moved
    double distance_m = 0.0;        // travelled over those steps
    double off_road_m = 0.0;        // sum over steps of the motion along the road normal
    double mean_angle_deg = 0.0;    // mean of asin(n . d): the motion's climb out of the road
    double max_abs_angle_deg = 0.0;
};

// From the trajectory and each scan's road normal (sensor frame; empty where none was found).
// Steps shorter than min_step_m are skipped (a car at rest).
VerticalConsistency verticalConsistency(const std::vector<Eigen::Isometry3d>& T_world_sensor,
                                        const std::vector<std::optional<Eigen::Vector3d>>& normals,
                                        double min_step_m = 0.05);

}  // namespace ndtslam::odometry
