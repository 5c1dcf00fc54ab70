#pragma once
// Ground constraint for the odometry's height, roll and pitch (beyond the paper).
//
// NDT on voxel-downsampled city scans drifts in pitch: the estimate noses down and climbs a few
// decimetres a minute (the paper's altitude problem). The road is the one surface every scan
// sees around the vehicle, so z, roll and pitch are taken from it: the
// local map's ground is fitted per column as a plane, and the scan's ground points are matched
// point-to-plane (LeGO-LOAM takes the same three from the ground). x, y and yaw stay NDT's.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/core/voxel_hash.hpp"

namespace ndtslam::odometry {

struct GroundConfig {
    bool enabled = true;     // default mode only; paper mode is the paper's NDT alone
    double cell = 2.0;       // m: column edge of the map's ground grid
    double band = 0.3;       // m: a column's ground = its points up to this above its lowest
    int min_points = 6;      // map points a column's plane needs
    double max_rms = 0.03;   // m: plane fit residual above which a column is not ground
    double max_slope_deg = 15.0;
    double gate = 0.10;      // m: scan points farther from their column's plane are not ground
    // m: scan points farther from the sensor (horizontally) are not matched to the road; 0 =
    // all. A laser's elevation error e moves its ring on the road by range x e in height, so
    // far rings mislead z, roll and pitch most: with lasers 0.1 deg off (1 sigma), 150 s of the
    // sparse scenario are 0.59 m off in altitude on average with all points, 0.22 m within
    // 20 m (0.12 m within 15 m, but then KITTI 07's 12 m keyframe steps lose roll and pitch).
    double max_range = 20.0;
    double huber = 0.05;     // m: robust loss of the point-to-plane residual
    int iterations = 6;
    int min_matches = 100;   // fewer scan ground points: the NDT pose is kept
    // Laser rings on the road lie at the same ranges in every scan: matched with all of them,
    // NDT is pulled towards the pose of the scan that made the map's rings. While the local map
    // is the first scan alone that is zero motion, and a car that sets off slowly is held there
    // for good (exp1 seed 2: 120 m mean error). So NDT matches the scan without its ground
    // points then (x, y and yaw from that match, z, roll and pitch from the prediction; the road
    // sets them next), and afterwards with every ndt_ground_stride-th ground point only (the
    // ground still steadies z, roll and pitch; matched without any, the horizontal error of 18
    // simulated drives grew 2-3x). Ground = within ndt_ground_band above the lowest point of
    // its column (sensor frame, `cell` columns); 0 = off, every point matched (the paper's way).
    // The road's rings and vehicles driving along with the ego held three of 36 simulated 60 s
    // drives at zero motion (58-120 m lost) without the band; with 0.25 m and 2 none.
    double ndt_ground_band = 0.25;  // m
    int ndt_ground_stride = 2;      // 1 = all ground points once the map holds 2+ keyframes
};
// The scan without its ground points (see GroundConfig::ndt_ground_band), in input order;
// keep_every > 0 keeps every keep_every-th ground point too.
PointCloud withoutGround(const PointCloud& scan, double cell, double band, int keep_every = 0);

// Ground planes z = a (x - cx) + b (y - cy) + c per column of a world-frame cloud.
class GroundMap {
public:
    GroundMap() = default;
    GroundMap(const std::vector<Eigen::Vector3f>& world_points, const GroundConfig& config);
    // Unit normal n (n.z() > 0) and offset d of the plane n.p = d of the column holding (x, y).
    bool plane(double x, double y, Eigen::Vector3d& n, double& d) const;
    std::size_t columns() const { return planes_.size(); }

private:
    struct Plane {
        Eigen::Vector3d n;
        double d;
    };
    double inv_cell_ = 0.5;
    VoxelIndexMap index_{16};
    std::vector<Plane> planes_;
};

struct GroundFit {
    Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();
    int matches = 0;          // scan points used (last iteration)
    double rms = 0.0;         // m: point-to-plane residual of those
    bool applied = false;     // false: too few matches or ill-conditioned; pose unchanged
};

// Refines z (world), roll and pitch (sensor axes) of `T_world_sensor` so that the scan's ground
// points lie on the map's ground planes (Gauss-Newton, Huber weights); x, y and yaw unchanged.
GroundFit refineOnGround(const GroundMap& ground, const PointCloud& scan, const Eigen::Isometry3d& T_world_sensor,
                         const GroundConfig& config);

}  // namespace ndtslam::odometry
