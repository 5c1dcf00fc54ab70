#include "run_world.hpp"

#include "ndtslam/core/error.hpp"
#include "ndtslam/odometry/vertical.hpp"

namespace ndtslam::app {

Eigen::Isometry3d outputWorld(const std::string& frame, bool enu,
                              const std::optional<Eigen::Vector3d>& first_road) {
    Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
    if (frame != "level" || enu) return world;
    if (!first_road) throw Error("--world-frame", "level: no road found in the first scan");
    world.linear() = odometry::levelRotation(*first_road);
    return world;
}

nlohmann::ordered_json verticalJson(const std::vector<Eigen::Isometry3d>& poses,
                                    const std::vector<std::optional<Eigen::Vector3d>>& roads) {
    const odometry::VerticalConsistency v = odometry::verticalConsistency(poses, roads);
    return {{"steps", v.scans},
            {"distance_m", v.distance_m},
            {"off_road_m", v.off_road_m},
            {"off_road_per_100m", v.distance_m > 0.0 ? 100.0 * v.off_road_m / v.distance_m : 0.0},
            {"mean_angle_deg", v.mean_angle_deg},
            {"max_abs_angle_deg", v.max_abs_angle_deg}};
}

}  // namespace ndtslam::app
