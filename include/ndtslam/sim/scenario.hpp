#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "ndtslam/sim/city.hpp"
#include "ndtslam/sim/ride.hpp"

namespace ndtslam::sim {

// Velodyne HDL-32E as the paper's Figure 5 mounts it: on the roof, x pointing backwards.
// lidarPreset gives the other sensors.
struct LidarConfig {
    std::string preset = "hdl32e";  // the lidarPreset name (scenario.json records it)
    std::string model = "HDL-32E";
    int lasers = 32;
    double elevation_min_deg = -30.67, elevation_max_deg = 10.67;
    int firings = 2250;          // per revolution: 0.16 deg azimuth step at 10 Hz
    double rate_hz = 10.0;
    double min_range = 1.0, max_range = 100.0;
    // Per-laser elevations (deg, any order); empty: `lasers` spaced evenly from min to max.
    std::vector<double> elevations_deg;
    // Calibration residuals: each laser's ray points this far (1 sigma, deg) off the elevation
    // and azimuth its points are reported at, fixed for the sensor (drawn from the seed).
    double laser_offset_sd_deg = 0.1;
    // Range noise (1 sigma, m) at normal incidence, plus a share of the range extent of the
    // beam's footprint on the surface (divergence x range x tan(incidence)), which makes
    // grazing returns on the road noisier: fitted to KITTI's HDL-64E rings (0.7 cm at 5 m,
    // 4 cm at 20-25 m on the road).
    double range_noise = 0.01;
    double beam_divergence = 0.002;  // rad, full angle of the beam
    double footprint_noise = 0.04;
    // Returns fade with reflectivity, incidence and range: the sensor reaches max_range on a
    // target of reference_reflectivity at normal incidence and sqrt(reflectivity x
    // cos(incidence)^backscatter_exponent / reference) of it otherwise (received power ~ 1 /
    // range^2; rough surfaces such as asphalt scatter back more at grazing angles than a
    // Lambertian one). HDL-64E: 120 m on cars and foliage, about 50 m on pavement.
    double reference_reflectivity = 0.8;
    double backscatter_exponent = 0.3;
    double dropout = 0.01;       // share of returns lost at random besides
    // A beam that straddles a depth edge returns a range between the two surfaces (mixed
    // pixel), weighted by the share of its footprint on each.
    bool mixed_pixels = true;
    double mount_height = 1.9;   // m above the ground contact point of the vehicle
    double mount_yaw_deg = 180.0;  // x pointing backwards
    // Tilt of the sensor about the vehicle's lateral axis (+: up towards the vehicle's front):
    // a sensor that is not mounted level, as on most real cars.
    double mount_pitch_deg = 0.0;
    // Added to every laser's elevation in the points reported (the rays stay true): an
    // intrinsic calibration error, such as the 0.22 deg that KITTI's recordings lack.
    double elevation_bias_deg = 0.0;
    bool distortion = true;      // false: every firing at the scan's mid time (no motion blur)
};

// One other road user. Platoon vehicles drive with the ego (gap along the route that varies
// with the distance driven, so they stop when the ego stops); oncoming vehicles drive the route
// backwards at their own speed. Parked cars are the city's (CityConfig::parking_occupancy):
// the paper's traffic density counts the moving vehicles around the ego.
struct Actor {
    enum class Kind { Platoon, Oncoming } kind = Kind::Platoon;
    int type = 0;                 // index into vehicleTypes()
    double gap = 0, amplitude = 0, wavelength = 100, phase = 0;  // platoon
    double lateral = 0, lateral_to = 0, t_change = 1e18;         // lane change over 4 s
    double s0 = 0, t0 = 0, speed = 0, t_end = 1e18;              // oncoming
};

struct VehicleType {
    const char* name;
    double length, width, height;
};
// car, van, truck, double-decker bus (4.5 m, as the paper's reference [20] measured).
const std::vector<VehicleType>& vehicleTypes();

struct ScenarioConfig {
    std::string name;
    Urbanization urbanization = Urbanization::Suburban;
    // The streets: empty for the urbanization level's (cityPreset), "residential" for
    // residentialStreetPreset.
    std::string street;
    bool dense_traffic = false;
    double duration = 64.0;          // s
    std::uint64_t seed = 1;
    double speed_max = 50.0 / 3.6;   // m/s
    // m: "vehicles surrounding the ego" (paper section 4); `run --traffic-radius 25` counts
    // in the same circle (the detector's default is 20 m).
    double count_radius = 25.0;
    int vehicles_min = 2, vehicles_max = 5;  // normal 2-5, dense 8-12 (paper section 4)
    double bus_share = 0.08;         // share of double-decker buses among the other vehicles
    // Origin of the local ENU frame (Tsim Sha Tsui, Hong Kong) and 1 Hz RTK/INS noise (m).
    double origin_lat = 22.2988, origin_lon = 114.1722, origin_h = 10.0;
    double gnss_sd_horizontal = 0.02, gnss_sd_vertical = 0.03;
    // The carriageway's crossfall (CityConfig::camber): 2.5 %, what road design asks of an
    // asphalt carriageway so that rain runs off to the kerbs.
    double camber = 0.025;
    RideConfig ride;  // the ego body's roll and pitch on its suspension
    LidarConfig lidar;
};

std::vector<std::string> presetNames();
// The scenario the simulator is checked against KITTI in (scenarioPreset below).
inline constexpr const char* kRealismScenario = "kitti-residential";

// Spinning sensors by name: hdl32e (the paper's, above), hdl64e (as KITTI mounts it: 1.73 m
// up, x forward, its two blocks of lasers from +2.0 to -24.33 deg), vlp16 (+-15 deg) and
// os1-64 (+-16.6 deg, 1024 firings); all but the HDL-64E space their lasers evenly over the
// elevation span. Error naming `where` for an unknown name.
LidarConfig lidarPreset(const std::string& name, const std::string& where = "--lidar");
std::vector<std::string> lidarNames();
// exp1-sparse-normal ... exp6-suburban-dense with the paper's durations (395, 400, 124, 124,
// 64, 64 s), and kitti-residential: 60 s on a residential street (residentialStreetPreset)
// with KITTI's HDL-64E, the scene for checking the simulator against KITTI's scans. Throws
// Error listing the names for an unknown one.
ScenarioConfig scenarioPreset(const std::string& name);
// Sets the drive's length; throws Error naming `option` unless it is in (0, 4000] s.
void setDuration(ScenarioConfig& config, double seconds, const std::string& option);

struct Scenario {
    ScenarioConfig config;
    City city;
    std::vector<double> knot_t, knot_s;  // ego arc length over time (piecewise linear)
    std::vector<Actor> actors;
    Ride ride;
    Eigen::Isometry3d T_vehicle_lidar = Eigen::Isometry3d::Identity();

    double egoS(double t) const;
    double egoSpeed(double t) const;  // m/s along the route
    // Pose of a vehicle frame (x forward, z up, origin on the ground) at arc length s and
    // lateral offset (left of the route), following the ground's slope.
    Eigen::Isometry3d poseOnRoute(double s, double lateral, bool reversed) const;
    // The ego's body: on the road (poseOnRoute), riding on its suspension (ride).
    Eigen::Isometry3d egoPose(double t) const;
    Eigen::Isometry3d lidarPose(double t) const { return egoPose(t) * T_vehicle_lidar; }
    Eigen::Isometry3d actorPose(std::size_t k, double t) const;
    bool actorExists(std::size_t k, double t) const;
    bool actorMoving(std::size_t k, double t) const;
    int scans() const { return int(std::floor(config.duration * config.lidar.rate_hz)); }
    double scanTime(int k) const { return 0.5 / config.lidar.rate_hz + double(k) / config.lidar.rate_hz; }
    // Vehicles whose centre is within count_radius (horizontal) of the LiDAR at time t.
    int vehiclesAround(double t, int* moving = nullptr) const;
    // Parked cars (the city's, not traffic) within count_radius of the LiDAR at time t.
    int parkedAround(double t) const;
};

// Builds the city, the ego's drive and the traffic; deterministic in config.seed.
Scenario makeScenario(const ScenarioConfig& config);

}  // namespace ndtslam::sim
