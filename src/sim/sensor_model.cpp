#include "ndtslam/sim/sensor_model.hpp"

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/city.hpp"

namespace ndtslam::sim {

std::vector<std::string> lidarNames() { return {"hdl32e", "hdl64e", "vlp16", "os1-64"}; }

LidarConfig lidarPreset(const std::string& name, const std::string& where) {
    LidarConfig c;  // hdl32e
    c.preset = name;
    if (name == "hdl32e") return c;
    c.mount_yaw_deg = 0.0;  // x forward, as KITTI's and most cars' mounts
    if (name == "hdl64e") {
        c.model = "HDL-64E";
        c.lasers = 64;
        // Two blocks of 32 lasers: the upper from +2 to -8.33 deg every 1/3 deg, the lower
        // from -8.83 to -24.33 every 1/2 deg (KITTI's full-resolution scans show both).
        for (int i = 0; i < 32; ++i) c.elevations_deg.push_back(2.0 - i / 3.0);
        for (int i = 0; i < 32; ++i) c.elevations_deg.push_back(-8.83 - 0.5 * i);
        c.elevation_min_deg = -24.33, c.elevation_max_deg = 2.0;
        c.firings = 2083;  // 0.17 deg at 10 Hz
        c.max_range = 120.0;
        c.mount_height = 1.73;  // KITTI's Velodyne above the road
        return c;
    }
    if (name == "vlp16") {
        c.model = "VLP-16";
        c.lasers = 16;
        c.elevation_min_deg = -15.0, c.elevation_max_deg = 15.0;
        c.firings = 1800;  // 0.2 deg at 10 Hz
        return c;
    }
    if (name == "os1-64") {
        c.model = "OS1-64";
        c.lasers = 64;
        c.elevation_min_deg = -16.6, c.elevation_max_deg = 16.6;
        c.firings = 1024;
        c.max_range = 120.0;
        return c;
    }
    std::string list;
    for (const auto& n : lidarNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error(where, "unknown sensor '" + name + "' (expected one of " + list + ")");
}


std::vector<double> laserElevationsDeg(const LidarConfig& L) {
    if (!L.elevations_deg.empty()) return L.elevations_deg;
    std::vector<double> e;
    for (int i = 0; i < L.lasers; ++i)
        e.push_back(L.elevation_min_deg + (L.elevation_max_deg - L.elevation_min_deg) *
                                              (L.lasers > 1 ? double(i) / (L.lasers - 1) : 0.0));
    return e;
}

LaserTable laserTable(const LidarConfig& L, std::uint64_t seed) {
    LaserTable t;
    Rng rng(hash64(seed, 0x1A5E7AB1Eull));  // one sensor unit per seed
    for (double e : laserElevationsDeg(L)) {
        t.reported_elevation.push_back(deg2rad(e + L.elevation_bias_deg));
        t.ray_elevation.push_back(deg2rad(e + rng.normal(0.0, L.laser_offset_sd_deg)));
        t.ray_azimuth_offset.push_back(deg2rad(rng.normal(0.0, L.laser_offset_sd_deg)));
    }
    return t;
}

double rangeSigma(const LidarConfig& L, double range, double cos_incidence) {
    const double c = std::clamp(cos_incidence, 0.03, 1.0);  // tan <= 33: the grazing limit
    const double tan_incidence = std::sqrt(1.0 - c * c) / c;
    return L.range_noise + L.footprint_noise * L.beam_divergence * range * tan_incidence;
}

namespace {
// (range / reach)^2 for a target of `reflectivity` > 0 head on, whose reach is max_range
// x sqrt(reflectivity / reference_reflectivity); at incidence c it is this over c^b.
double rangeOverNormalReachSquared(const LidarConfig& L, double reflectivity, double range) {
    return range * range * L.reference_reflectivity / (L.max_range * L.max_range * reflectivity);
}
}  // namespace

double detectionProbability(const LidarConfig& L, double reflectivity, double cos_incidence,
                            double range) {
    const double c = std::clamp(cos_incidence, 0.0, 1.0);
    const double incidence_term = std::pow(c, L.backscatter_exponent);
    if (!(reflectivity > 0.0) || !(incidence_term > 0.0)) return 0.0;
    // A soft limit: half the returns at `reach`, 94 % at 0.5 reach, 6 % at 2 reach.
    const double q = rangeOverNormalReachSquared(L, reflectivity, range) / incidence_term;
    return 1.0 / (1.0 + q * q);
}

bool returnDetected(const LidarConfig& L, double reflectivity, double cos_incidence, double range,
                    double u) {
    const double c = std::clamp(cos_incidence, 0.0, 1.0), b = L.backscatter_exponent;
    if (!(reflectivity > 0.0) || !(c > 0.0) || b > 1.0 || b < 0.0)
        return u < detectionProbability(L, reflectivity, cos_incidence, range);
    // u < 1 / (1 + q^2) with q = a / c^b: u a^2 < (1 - u) c^2b, where c^2 <= c^2b <= 1 for
    // b in [0, 1].
    const double a = rangeOverNormalReachSquared(L, reflectivity, range);
    const double lhs = u * a * a, rest = 1.0 - u;
    if (lhs < rest * c * c) return true;
    if (lhs >= rest) return false;
    return lhs < rest * std::pow(c, 2.0 * b);
}

}  // namespace ndtslam::sim
