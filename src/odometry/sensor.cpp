// Sensor presets and the guess of the sensor from a scan.
#include "ndtslam/odometry/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::odometry {

namespace {

// Velodyne's heads spin clockwise seen from above (their manuals); the Ouster OS1 carries
// per-point times, which take precedence, and spins the same way. Elevations from the data
// sheets; KITTI's HDL-64E needs its elevations raised by 0.22 deg (the value KITTI users apply).
const std::vector<SensorPreset>& presets() {
    static const std::vector<SensorPreset> all = {
        {"kitti", -1, 0.22, 120.0, 64, -24.9, 2.0},
        {"hdl64e", -1, 0.0, 120.0, 64, -24.9, 2.0},
        {"hdl32e", -1, 0.0, 100.0, 32, -30.67, 10.67},
        {"vlp16", -1, 0.0, 100.0, 16, -15.0, 15.0},
        {"os1-64", -1, 0.0, 120.0, 64, -16.6, 16.6},
    };
    return all;
}

std::string fixed1(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

// The preset whose lowest laser is nearest to `lowest` (within 3 deg) and whose ring count
// matches when known.
const SensorPreset* nearestPreset(double lowest, double highest, int rings) {
    const SensorPreset* best = nullptr;
    double best_d = 3.0;
    for (const SensorPreset& p : presets()) {
        if (p.name == "kitti") continue;
        if (rings > 0 && p.rings != rings) continue;
        // Returns stop short of the highest laser where nothing is up there (sky), never above.
        if (highest > p.highest_deg + 1.5) continue;
        const double d = std::abs(lowest - p.lowest_deg);
        if (d < best_d) best_d = d, best = &p;
    }
    return best;
}

}  // namespace

std::vector<std::string> sensorNames() {
    std::vector<std::string> names;
    for (const SensorPreset& p : presets()) names.push_back(p.name);
    return names;
}

SensorPreset sensorPreset(const std::string& name) {
    for (const SensorPreset& p : presets())
        if (p.name == name) return p;
    std::string list;
    for (const std::string& n : sensorNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error("--sensor", "unknown sensor '" + name + "' (expected auto, " + list + ")");
}

SensorGuess guessSensor(const PointCloud& scan, bool kitti_layout) {
    SensorGuess g;
    std::vector<double> elevation;
    elevation.reserve(scan.size());
    for (const Eigen::Vector3f& p : scan.points) {
        const double r = std::hypot(double(p.x()), double(p.y()));
        if (r > 2.0 && p.allFinite()) elevation.push_back(rad2deg(std::atan2(double(p.z()), r)));
    }
    if (elevation.size() < 1000) {
        g.evidence = "too few returns beyond 2 m (" + std::to_string(elevation.size()) + ")";
        return g;
    }
    std::sort(elevation.begin(), elevation.end());
    const double lowest = elevation[elevation.size() / 500];
    const double highest = elevation[elevation.size() - 1 - elevation.size() / 500];
    int rings = 0;
    if (scan.hasRing()) rings = int(std::set<std::uint16_t>(scan.ring.begin(), scan.ring.end()).size());
    const std::string seen = "returns from " + fixed1(lowest) + " to " + fixed1(highest) + " deg" +
                             (rings ? ", " + std::to_string(rings) + " rings" : "");
    const SensorPreset* p = nearestPreset(lowest, highest, rings);
    if (!p) {
        g.evidence = seen + ": no known sensor";
        return g;
    }
    g.found = true;
    g.preset = *p;
    g.evidence = seen;
    if (kitti_layout && p->name == "hdl64e") {
        g.preset = sensorPreset("kitti");
        g.evidence += ", KITTI folder layout";
    }
    return g;
}

void applySensorPreset(const SensorPreset& preset, const UserSet& user, OdometryConfig& config) {
    if (!user.deskew) config.deskew_azimuth = preset.deskew_azimuth;
    if (!user.vertical_correction) config.vertical_correction_deg = preset.vertical_correction_deg;
    if (!user.max_range) config.max_range = preset.max_range;
}

}  // namespace ndtslam::odometry
