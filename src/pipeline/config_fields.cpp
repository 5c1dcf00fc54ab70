#include "config_fields.hpp"

#include <algorithm>
#include <type_traits>

#include "ndtslam/core/error.hpp"

namespace ndtslam::pipeline::detail {

namespace {

template <typename T>
const char* typeName() {
    if constexpr (std::is_same_v<T, bool>) return "bool";
    else if constexpr (std::is_integral_v<T>) return "int";
    else if constexpr (std::is_floating_point_v<T>) return "float";
    else return "str";
}

template <typename T>
Field scalar(std::string key, T& ref, std::string meaning) {
    return {std::move(key), std::move(meaning), typeName<T>(), [&ref](const YAML::Node& n) { ref = n.as<T>(); },
            [&ref](YAML::Emitter& e) { e << ref; }};
}

Field doubles(std::string key, std::vector<double>& ref, std::string meaning) {
    return {std::move(key), std::move(meaning), "list[float]",
            [&ref](const YAML::Node& n) {
                ref = n.as<std::vector<double>>();
                if (ref.empty()) throw YAML::Exception(n.Mark(), "needs at least one value");
            },
            [&ref](YAML::Emitter& e) { e << YAML::Flow << ref; }};
}

Field vector3(std::string key, Eigen::Vector3d& ref, std::string meaning) {
    return {std::move(key), std::move(meaning), "list[float]",
            [&ref](const YAML::Node& n) {
                const auto v = n.as<std::vector<double>>();
                if (v.size() != 3) throw YAML::Exception(n.Mark(), "needs 3 values");
                ref = Eigen::Vector3d(v[0], v[1], v[2]);
            },
            [&ref](YAML::Emitter& e) {
                e << YAML::Flow << std::vector<double>{ref.x(), ref.y(), ref.z()};
            }};
}

// A field written as a word: `parse` throws Error for an unknown one.
template <typename T, typename Parse, typename Print>
Field word(std::string key, T& ref, Parse parse, Print print, std::string meaning) {
    return {std::move(key), std::move(meaning), "str",
            [&ref, parse](const YAML::Node& n) { ref = parse(n.as<std::string>()); },
            [&ref, print](YAML::Emitter& e) { e << print(ref); }};
}

void addOdometry(Fields& f, odometry::OdometryConfig& o) {
    const std::string p = "odometry.";
    f.push_back(scalar(p + "min_range", o.min_range, "m: nearer points are dropped"));
    f.push_back(scalar(p + "max_range", o.max_range, "m: farther points are dropped"));
    f.push_back(scalar(p + "remove_ego", o.remove_ego, "drop the box around the sensor"));
    f.push_back(
        vector3(p + "ego_box_half", o.ego_box_half, "m: half extents of that box (x, y, z)"));
    f.push_back(scalar(p + "voxel", o.voxel, "m: scan downsampling (0 = off)"));
    f.push_back(scalar(p + "vertical_correction_deg", o.vertical_correction_deg,
                       "deg: lift of each point's elevation (KITTI's HDL-64E: 0.22)"));
    f.push_back(word(
        p + "deskew_azimuth", o.deskew_azimuth,
        [](const std::string& s) { return odometry::deskewAzimuthFromString(s); },
        odometry::deskewAzimuthToString,
        "off | cw | ccw: sweep times of scans without per-point times from the azimuth"));
    f.push_back(scalar(p + "deskew_times", o.deskew_times,
                       "deskew with per-point times where scans carry them"));
    f.push_back(
        doubles(p + "resolutions", o.resolutions, "m: NDT levels of every step, coarse to fine"));
    f.push_back(doubles(p + "first_resolutions", o.first_resolutions,
                        "m: levels of the first step and of re-initialisation"));
    f.push_back(scalar(p + "coarse_stride", o.coarse_stride,
                       "levels above the finest match every n-th point"));
    f.push_back(scalar(p + "reinit_min_matched", o.reinit_min_matched,
                       "re-initialise below this share of the typical matched fraction"));
    f.push_back(scalar(p + "remove_moving", o.remove_moving, "drop points of vehicles that moved"));
    f.push_back(scalar(p + "remap_degenerate", o.remap_degenerate,
                       "keep the prediction along directions a scan leaves weak"));
    f.push_back(scalar(p + "min_points", o.min_points, "scans with fewer points are flagged"));
    f.push_back(scalar(p + "keyframe_distance", o.keyframe_distance, "m between keyframes"));
    f.push_back(scalar(p + "keyframe_angle_deg", o.keyframe_angle_deg, "deg between keyframes"));
    f.push_back(
        scalar(p + "local_map_keyframes", o.local_map_keyframes, "keyframes in the local map"));
    f.push_back(scalar(p + "map_voxel", o.map_voxel, "m: local map downsampling"));
    f.push_back(scalar(p + "degenerate.t", o.degenerate.t,
                       "translation Hessian eigenvalue ratio below which a scan is degenerate"));
    f.push_back(scalar(p + "degenerate.r", o.degenerate.r, "the same for rotation"));
}

void addNdt(Fields& f, ndt::NdtConfig& n) {
    const std::string p = "odometry.ndt.";
    f.push_back(word(
        p + "neighbors", n.neighbors, ndt::neighborSearchFromString,
        [](ndt::NeighborSearch s) { return ndt::toString(s); },
        "direct1 | direct7 | direct27 | radius (PCL's): cells each point is scored in"));
    f.push_back(scalar(p + "transformation_epsilon", n.transformation_epsilon,
                       "m / rad: stop when the step is shorter"));
    f.push_back(scalar(p + "step_size", n.step_size, "More-Thuente step bound"));
    f.push_back(scalar(p + "max_iterations", n.max_iterations, "Newton iterations per level"));
    f.push_back(scalar(p + "outlier_ratio", n.outlier_ratio, "uniform share of the score mixture"));
    f.push_back(
        scalar(p + "min_points_per_cell", n.min_points_per_cell, "points a cell needs (eq 2)"));
    f.push_back(
        scalar(p + "min_eigen_ratio", n.min_eigen_ratio, "cell covariance eigenvalue floor"));
    f.push_back(scalar(p + "num_threads", n.num_threads, "threads (0 = all cores; same result)"));
    f.push_back(scalar(p + "residual_max_points", n.residual_max_points,
                       "points in eq 4's mean residual (0 = all)"));
    f.push_back(scalar(p + "inlier_distance_m", n.inlier_distance_m,
                       "m: a point this near a target point is an inlier"));
}

void addGround(Fields& f, odometry::GroundConfig& g) {
    const std::string p = "odometry.ground.";
    f.push_back(
        scalar(p + "enabled", g.enabled, "z, roll and pitch from the road after each match"));
    f.push_back(scalar(p + "cell", g.cell, "m: column edge of the ground grid"));
    f.push_back(
        scalar(p + "band", g.band, "m: a column's ground is this far above its lowest point"));
    f.push_back(scalar(p + "min_points", g.min_points, "map points a column's plane needs"));
    f.push_back(
        scalar(p + "max_rms", g.max_rms, "m: plane fit residual above which it is not ground"));
    f.push_back(
        scalar(p + "max_slope_deg", g.max_slope_deg, "deg: steeper columns are not ground"));
    f.push_back(scalar(p + "gate", g.gate, "m: scan points farther from the plane are not ground"));
    f.push_back(scalar(p + "max_range", g.max_range,
                       "m: scan points farther from the sensor are not matched to the road (0 = all)"));
    f.push_back(scalar(p + "huber", g.huber, "m: robust loss of the point-to-plane residual"));
    f.push_back(scalar(p + "iterations", g.iterations, "Gauss-Newton iterations"));
    f.push_back(scalar(p + "min_matches", g.min_matches, "fewer ground matches keep the NDT pose"));
    f.push_back(scalar(p + "ndt_ground_band", g.ndt_ground_band,
                       "m: ground points NDT thins out (0 = NDT sees every point)"));
    f.push_back(
        scalar(p + "ndt_ground_stride", g.ndt_ground_stride, "NDT keeps every n-th ground point"));
}

void addUncertainty(Fields& f, odometry::OdometryConfig& o) {
    std::string p = "odometry.paper.";
    f.push_back(scalar(p + "C_t", o.paper.C_t, "eq 5: weight of the convergence time"));
    f.push_back(scalar(p + "C_N", o.paper.C_N, "eq 6: weight of the iterations"));
    f.push_back(scalar(p + "C_p", o.paper.C_p, "eq 9: translation scale"));
    f.push_back(scalar(p + "C_r", o.paper.C_r, "eq 10: rotation scale"));
    f.push_back(scalar(p + "machine_time", o.paper.machine_time,
                       "eq 5 from the measured time (else a machine-independent stand-in)"));
    p = "odometry.verdict.";
    uncertainty::VerdictConfig& v = o.verdict;
    f.push_back(
        scalar(p + "min_matched_fraction", v.min_matched_fraction, "share of points in cells"));
    f.push_back(scalar(p + "second_start_m", v.second_start_m, "m: offset of the second start"));
    f.push_back(scalar(p + "second_start_deg", v.second_start_deg, "deg: its yaw offset"));
    f.push_back(scalar(p + "agree_m", v.agree_m, "m: the two starts agree within this"));
    f.push_back(scalar(p + "agree_deg", v.agree_deg, "deg: and this"));
    f.push_back(scalar(p + "min_conditioning", v.min_conditioning,
                       "translation Hessian eigenvalue ratio a reliable match needs"));
    f.push_back(
        scalar(p + "min_inlier_fraction", v.min_inlier_fraction, "share of inliers it needs"));
    f.push_back(scalar(p + "max_median_residual_m", v.max_median_residual_m,
                       "m: median residual it allows"));
}

void addGraph(Fields& f, graph::SlamConfig& c) {
    f.push_back(word(
        "edge_model", c.edge_model, graph::edgeModelFromString,
        [](graph::EdgeModel m) { return graph::toString(m); },
        "paper (eq 8-10) | hessian | fixed | geometry: odometry edge information"));
    f.push_back(
        scalar("hessian_scale", c.hessian_scale, "edge_model hessian: information = scale x H"));
    f.push_back(scalar("fixed_sigma_t", c.fixed_sigma_t, "m: edge_model fixed"));
    f.push_back(scalar("fixed_sigma_r_deg", c.fixed_sigma_r_deg, "deg: edge_model fixed"));
    f.push_back(scalar("optimize_every", c.optimize_every,
                       "keyframes between optimisations (0 = loops, end)"));
    f.push_back(scalar("radius95_scale", c.radius95_scale, "scale of the graph's 95 % radius"));
    f.push_back(scalar("radius95_per_m", c.radius95_per_m,
                       "drift model: radius per metre travelled (0 = graph)"));
    f.push_back(scalar("radius95_floor_m", c.radius95_floor_m, "m: drift model's floor"));
    f.push_back(
        scalar("radius95_moving_gain", c.radius95_moving_gain, "drift model's traffic gain"));
    graph::LoopConfig& l = c.loop;
    f.push_back(scalar("loop.enabled", l.enabled, "close loops"));
    f.push_back(scalar("loop.min_travel", l.min_travel, "m travelled since a candidate"));
    f.push_back(scalar("loop.max_distance", l.max_distance, "m between the keyframes"));
    f.push_back(
        scalar("loop.target_neighbors", l.target_neighbors, "keyframes each side in the target"));
    f.push_back(scalar("loop.max_residual", l.max_residual, "m: mean residual a loop may have"));
    f.push_back(scalar("loop.min_matched", l.min_matched,
                       "share of the typical matched fraction it needs"));
    f.push_back(scalar("loop.attempt_spacing", l.attempt_spacing, "m of travel between attempts"));
    f.push_back(doubles("loop.resolutions", l.resolutions, "m: NDT levels of the verification"));
    f.push_back(
        doubles("loop.yaw_guesses_deg", l.yaw_guesses_deg, "deg: yaw starts of the verification"));
    graph::GnssConfig& g = c.gnss;
    f.push_back(
        scalar("gnss.sigma_horizontal", g.sigma_horizontal, "m: for fixes without a covariance"));
    f.push_back(scalar("gnss.sigma_vertical", g.sigma_vertical, "m: the same, up"));
    f.push_back(scalar("gnss.max_gap", g.max_gap, "s: fixes farther from a scan are skipped"));
    f.push_back(scalar("gnss.min_spread", g.min_spread, "m of fixes needed to fix the heading"));
    f.push_back(
        scalar("gnss.up_sigma_deg", g.up_sigma_deg, "deg: roll/pitch prior of the first keyframe"));
}

bool has(const Fields& table, const std::string& key) {
    return std::any_of(table.begin(), table.end(), [&](const Field& f) { return f.key == key; });
}

std::string without(const std::string& prefix, const std::string& s) {
    return s.rfind(prefix, 0) == 0 ? s.substr(prefix.size()) : "";
}

}  // namespace

Fields fields(graph::SlamConfig& c) {
    Fields f;
    addOdometry(f, c.odometry);
    addNdt(f, c.odometry.ndt);
    addGround(f, c.odometry.ground);
    addUncertainty(f, c.odometry);
    addGraph(f, c);
    return f;
}

std::string movedKey(const std::string& flat, const Fields& table) {
    if (flat == "deskew") return "odometry.deskew_azimuth";
    if (flat == "ground") return "odometry.ground.enabled";
    if (flat == "loops") return "loop.enabled";
    if (flat == "degenerate_ratio_t") return "odometry.degenerate.t";
    if (flat == "degenerate_ratio_r") return "odometry.degenerate.r";
    const std::vector<std::string> candidates = {"odometry." + flat,
                                                 "odometry.ndt." + flat,
                                                 "odometry.paper." + flat,
                                                 "odometry.ground." + flat,
                                                 "odometry.ground." + without("ground_", flat),
                                                 "loop." + without("loop_", flat),
                                                 "gnss." + without("gnss_", flat)};
    for (const std::string& k : candidates)
        if (k.back() != '.' && has(table, k)) return k;
    return "";
}

}  // namespace ndtslam::pipeline::detail
