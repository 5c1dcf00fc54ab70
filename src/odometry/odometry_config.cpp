// The odometry's settings: default mode's are the struct's own, paper mode is a preset.
#include "ndtslam/core/error.hpp"
#include "ndtslam/odometry/odometry.hpp"

namespace ndtslam::odometry {

Mode modeFromString(const std::string& s) {
    if (s == "paper") return Mode::Paper;
    if (s == "default") return Mode::Default;
    throw Error("--mode", "unknown mode '" + s + "' (expected paper or default)");
}
std::string toString(Mode m) { return m == Mode::Paper ? "paper" : "default"; }

int deskewAzimuthFromString(const std::string& s, const std::string& where) {
    if (s == "off") return 0;
    if (s == "cw") return -1;
    if (s == "ccw") return 1;
    throw Error(where, "expected off, cw or ccw, got '" + s + "'");
}
std::string deskewAzimuthToString(int sign) { return sign == 0 ? "off" : sign < 0 ? "cw" : "ccw"; }

ndt::NdtConfig OdometryConfig::localMapNdt() {
    ndt::NdtConfig c;
    c.transformation_epsilon = 1e-3;
    c.residual_max_points = 1000;
    return c;
}

uncertainty::VerdictConfig OdometryConfig::localMapVerdict() {
    uncertainty::VerdictConfig c;
    c.max_median_residual_m = 0.5;
    c.min_inlier_fraction = 0.3;
    c.min_matched_fraction = 0.15;
    return c;
}

OdometryConfig OdometryConfig::paperMode() {
    OdometryConfig c;
    c.mode = Mode::Paper;
    c.voxel = 0.2;
    c.ndt = ndt::NdtConfig{};                       // PCL's defaults: epsilon 0.01, step 0.1
    c.ndt.neighbors = ndt::NeighborSearch::Radius;  // PCL's NDT
    c.resolutions = {2.0};
    c.first_resolutions = {2.0};
    c.coarse_stride = 1;
    c.keyframe_distance = 2.0;
    c.local_map_keyframes = 10;
    c.ground.enabled = false;
    c.ground.ndt_ground_band = 0.0;
    c.ground.ndt_ground_stride = 1;
    c.remove_moving = false;
    c.remap_degenerate = false;
    c.deskew_times = false;  // the paper does not deskew; --deskew times turns it on
    c.verdict = uncertainty::VerdictConfig{};
    return c;
}

OdometryConfig OdometryConfig::forMode(Mode m) {
    return m == Mode::Paper ? paperMode() : OdometryConfig{};
}

}  // namespace ndtslam::odometry
