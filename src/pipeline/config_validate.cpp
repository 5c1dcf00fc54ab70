// Range checks of the run configuration, named by their YAML keys.
#include <cmath>
#include <functional>

#include "ndtslam/core/error.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

namespace ndtslam::pipeline {

namespace {

using Need = std::function<void(bool ok, const char* key, const char* rule)>;

void checkOdometry(const odometry::OdometryConfig& o, const Need& need) {
    need(o.min_range >= 0.0 && o.max_range > o.min_range, "odometry.min_range/max_range",
         "need 0 <= min_range < max_range");
    need(o.voxel >= 0.0, "odometry.voxel", "must be >= 0 (0 = off)");
    need(o.map_voxel > 0.0, "odometry.map_voxel", "must be positive metres");
    need(o.keyframe_distance >= 0.0 && o.keyframe_angle_deg >= 0.0,
         "odometry.keyframe_distance/keyframe_angle_deg", "must be >= 0");
    need(o.local_map_keyframes >= 1, "odometry.local_map_keyframes", "must be at least 1");
    need(o.reinit_min_matched >= 0.0 && o.reinit_min_matched <= 1.0, "odometry.reinit_min_matched",
         "must be in [0, 1]");
    need(!o.resolutions.empty() && !o.first_resolutions.empty(),
         "odometry.resolutions/first_resolutions", "must not be empty");
    need(o.coarse_stride >= 1, "odometry.coarse_stride", "must be at least 1");
    for (double r : o.resolutions)
        need(r > 0.0, "odometry.resolutions", "values must be positive metres");
    for (double r : o.first_resolutions)
        need(r > 0.0, "odometry.first_resolutions", "values must be positive metres");
    need(o.degenerate.t >= 0.0 && o.degenerate.t < 1.0 && o.degenerate.r >= 0.0 &&
             o.degenerate.r < 1.0,
         "odometry.degenerate.t/r", "must be in [0, 1)");
    need(o.min_points >= 0, "odometry.min_points", "must be >= 0");
    const ndt::NdtConfig& n = o.ndt;
    need(n.num_threads >= 0, "odometry.ndt.num_threads", "must be at least 1 (or 0 for all cores)");
    need(n.transformation_epsilon > 0.0, "odometry.ndt.transformation_epsilon", "must be positive");
    need(n.step_size > 0.0, "odometry.ndt.step_size", "must be positive");
    need(n.max_iterations >= 1, "odometry.ndt.max_iterations", "must be at least 1");
    need(n.outlier_ratio > 0.0 && n.outlier_ratio < 1.0, "odometry.ndt.outlier_ratio",
         "must be in (0, 1)");
    need(n.min_points_per_cell >= 3, "odometry.ndt.min_points_per_cell", "must be at least 3");
    need(n.min_eigen_ratio > 0.0 && n.min_eigen_ratio <= 1.0, "odometry.ndt.min_eigen_ratio",
         "must be in (0, 1]");
    need(n.residual_max_points >= 0, "odometry.ndt.residual_max_points", "must be >= 0 (0 = all)");
    need(n.inlier_distance_m > 0.0, "odometry.ndt.inlier_distance_m", "must be positive metres");
}

void checkGround(const odometry::GroundConfig& g, const Need& need) {
    need(g.cell > 0.0 && g.band > 0.0 && g.max_rms > 0.0 && g.gate > 0.0 && g.huber > 0.0,
         "odometry.ground.cell/band/max_rms/gate/huber", "must be positive metres");
    need(g.min_points >= 3, "odometry.ground.min_points", "must be at least 3");
    need(g.max_slope_deg > 0.0 && g.max_slope_deg < 90.0, "odometry.ground.max_slope_deg",
         "must be in (0, 90)");
    need(g.iterations >= 1, "odometry.ground.iterations", "must be at least 1");
    need(g.min_matches >= 3, "odometry.ground.min_matches", "must be at least 3");
    need(g.ndt_ground_band >= 0.0, "odometry.ground.ndt_ground_band",
         "must be metres >= 0 (0 = the ground stays in NDT)");
    need(g.ndt_ground_stride >= 1, "odometry.ground.ndt_ground_stride",
         "must be at least 1 (1 = every ground point)");
}

void checkUncertainty(const odometry::OdometryConfig& o, const Need& need) {
    const uncertainty::PaperModelConfig& p = o.paper;
    need(p.C_p > 0.0 && p.C_r > 0.0 && p.C_t >= 0.0 && p.C_N >= 0.0,
         "odometry.paper.C_p/C_r/C_t/C_N", "C_p and C_r must be positive, C_t and C_N >= 0");
    const uncertainty::VerdictConfig& v = o.verdict;
    need(v.min_matched_fraction >= 0.0 && v.min_matched_fraction <= 1.0 &&
             v.min_inlier_fraction >= 0.0 && v.min_inlier_fraction <= 1.0,
         "odometry.verdict.min_matched_fraction/min_inlier_fraction", "must be in [0, 1]");
    need(v.second_start_m >= 0.0 && v.second_start_deg >= 0.0 && v.agree_m > 0.0 &&
             v.agree_deg > 0.0,
         "odometry.verdict.second_start_m/second_start_deg/agree_m/agree_deg",
         "must be >= 0 (agree_*: positive)");
    need(v.min_conditioning >= 0.0 && v.min_conditioning < 1.0, "odometry.verdict.min_conditioning",
         "must be in [0, 1)");
    need(v.max_median_residual_m > 0.0, "odometry.verdict.max_median_residual_m",
         "must be positive metres");
}

void checkGraph(const graph::SlamConfig& c, const Need& need) {
    need(c.hessian_scale > 0.0 && c.fixed_sigma_t > 0.0 && c.fixed_sigma_r_deg > 0.0,
         "hessian_scale/fixed_sigma_t/fixed_sigma_r_deg", "must be positive");
    need(c.radius95_scale > 0.0, "radius95_scale", "must be positive");
    need(c.radius95_per_m >= 0.0 && c.radius95_floor_m >= 0.0, "radius95_per_m/radius95_floor_m",
         "must be >= 0");
    need(std::abs(c.radius95_moving_gain) <= 5.0, "radius95_moving_gain",
         "must be within [-5, 5] (per moving vehicle)");
    need(c.optimize_every >= 0, "optimize_every", "must be >= 0");
    const graph::LoopConfig& l = c.loop;
    need(l.min_travel >= 0.0 && l.max_distance > 0.0, "loop.min_travel/max_distance",
         "must be >= 0 / positive");
    need(l.target_neighbors >= 0, "loop.target_neighbors", "must be >= 0");
    need(l.max_residual > 0.0 && l.attempt_spacing >= 0.0, "loop.max_residual/attempt_spacing",
         "must be positive / >= 0 metres");
    need(l.min_matched >= 0.0 && l.min_matched <= 1.0, "loop.min_matched", "must be in [0, 1]");
    for (double r : l.resolutions)
        need(r > 0.0, "loop.resolutions", "values must be positive metres");
    need(!l.yaw_guesses_deg.empty(), "loop.yaw_guesses_deg", "needs at least one value");
    const graph::GnssConfig& g = c.gnss;
    need(g.sigma_horizontal > 0.0 && g.sigma_vertical > 0.0, "gnss.sigma_horizontal/sigma_vertical",
         "must be positive metres");
    need(g.max_gap > 0.0 && g.min_spread >= 0.0 && g.up_sigma_deg > 0.0,
         "gnss.max_gap/min_spread/up_sigma_deg", "must be positive");
}

}  // namespace

void validateConfig(const graph::SlamConfig& c, const std::string& source) {
    const Need need = [&](bool ok, const char* key, const char* rule) {
        if (!ok) throw Error(source.empty() ? std::string(key) : source + ": " + key, rule);
    };
    checkOdometry(c.odometry, need);
    checkGround(c.odometry.ground, need);
    checkUncertainty(c.odometry, need);
    checkGraph(c, need);
}

}  // namespace ndtslam::pipeline
