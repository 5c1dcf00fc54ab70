#pragma once
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ndtslam::app {

// The world `run` writes its outputs in: the first scan's frame, or with `level` that frame
// turned (no yaw) so that z is the first scan's road normal. GNSS priors (enu) make it ENU
// already. Throws Error naming --world-frame when level has no road to go by.
Eigen::Isometry3d outputWorld(const std::string& frame, bool enu,
                              const std::optional<Eigen::Vector3d>& first_road);

// run.json's vertical_consistency of the optimised poses and each scan's road normal.
nlohmann::ordered_json verticalJson(const std::vector<Eigen::Isometry3d>& poses,
                                    const std::vector<std::optional<Eigen::Vector3d>>& roads);

}  // namespace ndtslam::app
