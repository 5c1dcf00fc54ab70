#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::urban {

// Vehicle detection for the paper's traffic density (normal: 2-5 vehicles around the ego,
// dense: 8-12): ground removal, clustering of above-ground points, box bounds.
struct TrafficConfig {
    double radius = 20.0;            // m around the ego (horizontal)
    double ground_cell = 2.0;        // m: ground height = lowest point of the cell
    double min_height_above_ground = 0.3, max_height_above_ground = 5.0;
    double cluster_voxel = 0.3;      // m: occupied voxels touching (26-neighbourhood) join
    int min_points = 20;
    // Vehicle boxes (oriented in the ground plane): cars, vans, trucks, 4.5 m double-deckers.
    double min_length = 2.5, max_length = 14.0, min_width = 1.2, max_width = 3.0;
    double min_height = 1.0, max_height = 4.8;
    double moving_speed = 1.0;       // m/s: faster than this between scans is moving
    // Single faces: a vehicle beside or ahead of the ego often shows one side only, thinner
    // than min_width. Such a cluster counts as a vehicle (Vehicle::face) when its centre lies
    // within face_corridor m of the sensor's x axis (the road the ego drives on) and
    // face_reach m along it; fences and walls beside the road stay out (0: no faces). On 40 s
    // of each simulated scenario (seed 1, every 10th scan, 20 m) boxes alone count 2.15-2.73
    // vehicles in normal traffic and 3.55-5.70 in dense, with faces 2.23-2.75 and 5.17-6.00,
    // against 2.88-3.27 and 10.0-10.5 true.
    double face_corridor = 8.0, face_reach = 30.0;
    int normal_max = 5, dense_min = 8;
};

struct Vehicle {
    Eigen::Vector3d centre;  // sensor frame
    double length = 0, width = 0, height = 0;
    double yaw = 0;          // direction of the length axis (rad, sensor frame)
    std::size_t points = 0;
    bool moving = false;
    bool face = false;       // one side seen only (TrafficConfig::face_corridor)
};

// Vehicles in one scan (sensor frame).
std::vector<Vehicle> detectVehicles(const PointCloud& scan, const TrafficConfig& config);

// Marks vehicles that moved since the previous scan: T_prev_curr is the ego motion, dt the time
// between the scans. A vehicle without a match within 3 m is left as not moving.
void markMoving(std::vector<Vehicle>& current, const std::vector<Vehicle>& previous,
                const Eigen::Isometry3d& T_prev_curr, double dt, const TrafficConfig& config);

// Moving-object removal for odometry: per scan, detects vehicles, marks those that moved since
// the previous scan (after the given ego motion) and drops the points inside their boxes
// (grown by `margin`). While the given ego motion is slower than moving_speed (a start, a
// stop, a stalled match), every vehicle is dropped (all_when_slow): those driving along with
// the ego cannot be told from parked ones then, and they hold the match at zero motion. But
// parked cars may be most of what a sparse street shows, and without them the match stalls
// at zero motion instead; so apply() also hands back the scan without the moving ones only,
// for the odometry to match both ways. Keeps the previous scan's vehicles between calls.
class MovingObjectFilter {
public:
    explicit MovingObjectFilter(const TrafficConfig& config = {}, double margin = 0.3, bool all_when_slow = true)
        : config_(config), margin_(margin), all_when_slow_(all_when_slow) {}
    // The vehicles of a scan and each point's vehicle (-1: none; inside its box grown by the
    // margin). Touches no state: safe on another thread.
    struct Detection {
        std::vector<Vehicle> vehicles;
        std::vector<std::int32_t> label;
    };
    Detection detect(const PointCloud& scan) const;
    // Marks the moving ones against the previous call's and drops their points. `scan` is the
    // detected one or that scan moved point by point (deskewed: same points, same order).
    // `moving_only`, when given, is cleared, or, when every vehicle went because the ego was
    // slow, set to the scan without the moving ones only.
    PointCloud apply(const PointCloud& scan, const Detection& detection, const Eigen::Isometry3d& T_prev_curr, double dt,
                     std::size_t& removed, PointCloud* moving_only = nullptr);
    PointCloud operator()(const PointCloud& scan, const Eigen::Isometry3d& T_prev_curr, double dt,
                          std::size_t& removed) {
        return apply(scan, detect(scan), T_prev_curr, dt, removed);
    }
    // Vehicles the last apply() judged moving (not counting the ones dropped because the ego
    // barely moved): a measure of the traffic around the ego.
    int lastMoving() const { return last_moving_; }
private:
    TrafficConfig config_;
    double margin_;
    bool all_when_slow_;
    std::vector<Vehicle> previous_;
    bool has_previous_ = false;
    int last_moving_ = 0;
};

// The filter's settings for odometry, which hands it scans downsampled at `voxel`: vehicles
// within 40 m (farther ones hold few points), clusters joined across voxel centroids (1.5
// voxels) and fewer points to a vehicle (8) than in a raw scan.
TrafficConfig movingFilterConfig(double voxel);

// "light" (0-1), "normal" (2..normal_max), "intermediate" (between), "dense" (>= dense_min).
std::string trafficClass(double vehicles, const TrafficConfig& config);

}  // namespace ndtslam::urban
