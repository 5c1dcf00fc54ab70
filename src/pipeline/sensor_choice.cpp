#include "ndtslam/pipeline/pipeline.hpp"

namespace ndtslam::pipeline {

SensorChoice chooseSensor(const std::string& name, const PointCloud& first_scan, bool kitti_layout,
                          const odometry::UserSet& user, odometry::OdometryConfig& config) {
    SensorChoice c;
    if (name == "none") {
        c.evidence = "--sensor none";
        return c;
    }
    if (name != "auto") {
        const odometry::SensorPreset p = odometry::sensorPreset(name);
        odometry::applySensorPreset(p, user, config);
        c.preset = p.name;
        c.evidence = "--sensor " + name;
        return c;
    }
    if (config.mode == odometry::Mode::Paper) {
        c.evidence = "paper mode: no preset unless --sensor names one";
        return c;
    }
    const odometry::SensorGuess g = odometry::guessSensor(first_scan, kitti_layout);
    c.evidence = g.evidence;
    if (!g.found) {
        if (!first_scan.hasTime() && !user.deskew)
            c.warning = "cannot tell the sensor from the first scan (" + g.evidence +
                        "): scans without per-point times are not deskewed; give --sensor or "
                        "--deskew";
        return c;
    }
    odometry::applySensorPreset(g.preset, user, config);
    c.preset = g.preset.name;
    return c;
}

}  // namespace ndtslam::pipeline
