#pragma once
#include <memory>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"
#include "ndtslam/sim/scenario.hpp"

namespace ndtslam::sim {

// Ray casting of the HDL-32E in a scenario with Embree: the city is one static scene, each
// vehicle type one prototype scene, instanced per vehicle with its poses at the start and the
// end of the sweep (Embree's motion blur interpolates between them at each ray's time).
class LidarSimulator {
public:
    explicit LidarSimulator(const Scenario& scenario);
    ~LidarSimulator();
    LidarSimulator(const LidarSimulator&) = delete;
    LidarSimulator& operator=(const LidarSimulator&) = delete;

    // Scan k: points in the sensor frame at their own firing time (as the sensor delivers
    // them), in firing order; the head spins clockwise seen from above, each sweep starts and
    // ends at the sensor's -x axis, and the scan's time stamp is the middle of the sweep (when
    // the lasers point along +x). `times` (optional) gets each point's sweep fraction in [0,1].
    PointCloud scan(int k, std::vector<float>* times = nullptr) const;
    // scan(k) with PointCloud::time: each point's time relative to the scan's time stamp, in
    // seconds, as a driver stamps a spinning sensor's points (all 0 without motion distortion).
    PointCloud timedScan(int k) const;

    // One ray in the world frame (no noise, no dropout) against the static city at time t:
    // range in metres, or a negative number when nothing is hit within max_range.
    double castStatic(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ndtslam::sim
