#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace ndtslam::sim {

// The body's ride on its suspension: roll and pitch about the vehicle frame's origin (on the
// ground below the sensor), on top of the camber and slope the wheels follow. Each is
// a passenger car's body mode (frequency_hz, damping) shaken by the road's roughness: the
// response of a damped oscillator to white noise. KITTI 00's rates are alike from 5 to 11 m/s
// (roll 1.4-1.7, pitch 1.5-2.4 deg/s) and smaller below 3 m/s, so the amplitude is the same
// from full_speed up and falls in proportion to the speed below it: a car at rest stands still.
struct RideConfig {
    // 0: a rigid body on the road; 1: the ride below, measured in KITTI 00's reference.
    double scale = 1.0;
    // RMS of the roll and pitch rates (deg/s) that a 0.1 s step of the reference measures.
    // Roll: KITTI 00's 2,882 steps that turn less than 3 deg/s give 1.54 deg/s, which its scans
    // confirm (NDT's step rotations follow it). Pitch on the suspension tips the car's forward
    // motion up or down in the sensor's frame: KITTI's scans show the vertical component of a
    // step varying by about 2 mm (frames 13-99, the part its reference shares with NDT's and
    // KISS-ICP's estimates, a cubic trend removed), which 0.94 deg/s gives at 9.6 m/s. The
    // rest of KITTI's 2.20 deg/s pitches the car with the road's own unevenness, along which it
    // then drives, and the ground mesh has none of that.
    double roll_rate_deg = 1.54, pitch_rate_deg = 0.94;
    double full_speed = 4.0;  // m/s
    double frequency_hz = 1.3, damping = 0.3;  // body bounce and pitch of a passenger car
};

class Ride {
public:
    Ride() = default;
    // The ride over [0, duration] s, drawn from `seed`.
    Ride(const RideConfig& config, double duration, std::uint64_t seed);
    // The body's pose in the road-following vehicle frame at time t, driving at `speed` m/s.
    Eigen::Isometry3d pose(double t, double speed) const;

private:
    static constexpr double kSampleStep = 0.005;  // s: 200 Hz, far above the body modes
    double scale_ = 0.0, full_speed_ = 1.0;
    std::vector<Eigen::Vector2d> roll_pitch_;  // at full speed, every kSampleStep
};

}  // namespace ndtslam::sim
