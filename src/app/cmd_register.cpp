// `ndtslam register SOURCE TARGET`: one NDT match, the result as one JSON object on stdout.
#include <algorithm>
#include <fstream>
#include <cmath>
#include <iostream>
#include <optional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "ndtslam/uncertainty/verdict.hpp"

namespace ndtslam::app {

std::vector<double> parseNumberList(const std::string& option, const std::string& text) {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        std::size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
        if (item.empty() || used != item.size() || !std::isfinite(v))
            throw Error(option, "'" + text + "' is not a comma-separated list of numbers");
        out.push_back(v);
    }
    if (out.empty()) throw Error(option, "needs a value");
    return out;
}

std::vector<double> parseNumberList(const std::string& option, const std::string& text, std::size_t n) {
    const std::vector<double> v = parseNumberList(option, text);
    if (v.size() != n) throw Error(option, "needs " + std::to_string(n) + " comma-separated numbers");
    return v;
}

namespace {

std::string joinNumbers(const std::vector<double>& v) {
    std::ostringstream out;
    for (std::size_t k = 0; k < v.size(); ++k) out << (k ? "," : "") << v[k];
    return out.str();
}

struct RegisterOptions {
    std::string source, target;
    std::string resolution = joinNumbers(uncertainty::MatchConfig{}.resolutions);
    int coarse_stride = uncertainty::MatchConfig{}.coarse_stride;
    bool no_verify = false;
    std::string guess;
    std::string neighbors;
    int threads = 1;
    double voxel = 0.2;
    // NDT's own defaults, so that --help shows them.
    double epsilon = ndt::NdtConfig{}.transformation_epsilon;
    double step = ndt::NdtConfig{}.step_size;
    int max_iterations = ndt::NdtConfig{}.max_iterations;
    int min_points = ndt::NdtConfig{}.min_points_per_cell;
    double eigen_ratio = ndt::NdtConfig{}.min_eigen_ratio;
    double outlier_ratio = ndt::NdtConfig{}.outlier_ratio;
    std::string gt;
};

// A 4x4 matrix (16 numbers, row-major, whitespace separated) from a text file.
Eigen::Isometry3d readMatrixFile(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open ground-truth matrix file");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!(f >> M(r, c)) || !std::isfinite(M(r, c)))
                throw Error(path, "expected 16 numbers (a row-major 4x4 transform)");
    if (!isRigid(M)) throw Error(path, kNotRigid);
    Eigen::Isometry3d T;
    T.matrix() = M;
    return T;
}

nlohmann::ordered_json toJson(const Eigen::Matrix4d& M) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
    return rows;
}

// The match's settings from the options (NDT's own defaults where an option is not given).
uncertainty::MatchConfig matchConfig(const RegisterOptions& o) {
    uncertainty::MatchConfig match;
    ndt::NdtConfig& cfg = match.ndt;
    if (!o.neighbors.empty()) cfg.neighbors = ndt::neighborSearchFromString(o.neighbors);
    cfg.num_threads = o.threads;
    cfg.transformation_epsilon = o.epsilon;
    cfg.step_size = o.step;
    cfg.max_iterations = o.max_iterations;
    cfg.min_points_per_cell = o.min_points;
    cfg.min_eigen_ratio = o.eigen_ratio;
    cfg.outlier_ratio = o.outlier_ratio;
    match.resolutions = parseNumberList("--resolution", o.resolution);
    match.coarse_stride = o.coarse_stride;
    match.verify = !o.no_verify;
    uncertainty::validateMatchConfig(match, o.voxel, [](std::string setting) {
        if (setting == "resolutions") return std::string("--resolution");
        std::replace(setting.begin(), setting.end(), '_', '-');
        return "--" + setting;
    });
    return match;
}

Eigen::Isometry3d initialGuess(const std::string& text) {
    if (text.empty()) return Eigen::Isometry3d::Identity();
    const std::vector<double> g = parseNumberList("--guess", text);
    if (g.size() != 6) throw Error("--guess", "needs 6 values x,y,z,roll,pitch,yaw (deg)");
    return poseFromXYZRPY(g[0], g[1], g[2], deg2rad(g[3]), deg2rad(g[4]), deg2rad(g[5]));
}

nlohmann::ordered_json resultJson(const uncertainty::Match& m, const uncertainty::MatchConfig& match) {
    const ndt::RegistrationResult& r = m.result;
    nlohmann::ordered_json j;
    j["transform"] = toJson(r.T_target_source.matrix());
    const Eigen::Vector3d t = r.T_target_source.translation();
    j["translation_m"] = {t.x(), t.y(), t.z()};
    const Eigen::Vector3d rpy = rpyFromRotation(r.T_target_source.linear());
    j["rpy_deg"] = {rad2deg(rpy.x()), rad2deg(rpy.y()), rad2deg(rpy.z())};
    j["converged"] = r.converged;
    j["reliable"] = m.verdict.reliable;
    j["verdict"] = m.verdict.reliable ? "reliable" : m.verdict.reasonText();
    j["inlier_fraction"] = r.inlier_fraction;
    j["median_residual_m"] = r.median_residual_m;
    j["conditioning"] = m.verdict.conditioning;
    if (match.verify) {
        j["second_start_m"] = m.verdict.second_start_m;
        j["second_start_deg"] = m.verdict.second_start_deg;
        j["verify_time_s"] = m.verify_time_s;
    }
    j["iterations"] = r.iterations;
    j["evaluations"] = r.evaluations;
    j["time_s"] = r.time_s;
    j["target_time_s"] = r.target_time_s;
    j["score"] = r.score;
    j["nvtl"] = r.nvtl;
    j["mean_residual_m"] = r.mean_residual_m;
    j["matched_fraction"] = r.matched_fraction;
    nlohmann::ordered_json H = nlohmann::ordered_json::array();
    for (int a = 0; a < 6; ++a) {
        nlohmann::ordered_json row = nlohmann::ordered_json::array();
        for (int b = 0; b < 6; ++b) row.push_back(r.hessian(a, b));
        H.push_back(row);
    }
    j["hessian"] = H;
    j["hessian_order"] = "tx,ty,tz,rx,ry,rz (rotation vector, rad)";
    j["neighbors"] = ndt::toString(match.ndt.neighbors);
    j["resolutions_m"] = match.resolutions;
    return j;
}

int runRegister(const RegisterOptions& o) {
    const uncertainty::MatchConfig match = matchConfig(o);
    const Eigen::Isometry3d guess = initialGuess(o.guess);
    std::optional<Eigen::Isometry3d> gt;
    if (!o.gt.empty()) gt = readMatrixFile(o.gt);
    io::ReadInfo sinfo, tinfo;
    const PointCloud source = voxelDownsample(io::readPointCloud(o.source, {}, &sinfo), o.voxel);
    const PointCloud target = voxelDownsample(io::readPointCloud(o.target, {}, &tinfo), o.voxel);
    uncertainty::Match m;
    try {
        m = uncertainty::matchClouds(source, target, guess, match);
    } catch (const Error& e) {
        // The matcher names the role ("target", "source"); the user wants the file.
        if (e.where() == "target") throw Error(o.target, e.problem());
        if (e.where() == "source") throw Error(o.source, e.problem());
        throw;
    }
    nlohmann::ordered_json j = resultJson(m, match);
    j["source_points"] = source.size();
    j["target_points"] = target.size();
    if (gt) {
        j["translation_error_m"] = translationError(m.result.T_target_source, *gt);
        j["rotation_error_deg"] = rad2deg(rotationError(m.result.T_target_source, *gt));
    }
    std::cout << j.dump() << std::endl;
    if (!m.verdict.reliable)
        std::cerr << "ndtslam: warning: " << o.source << " -> " << o.target
                  << ": the match is not reliable: " << m.verdict.reasonText() << "\n";
    return 0;
}

}  // namespace

Action addRegisterCommand(CLI::App& app) {
    auto o = std::make_shared<RegisterOptions>();
    CLI::App* sub = app.add_subcommand("register", "Align SOURCE to TARGET with NDT (eq 1-3)");
    sub->add_option("SOURCE", o->source, "scan to align (.pcd, .ply, KITTI .bin)")->required();
    sub->add_option("TARGET", o->target, "reference scan or map")->required();
    sub->add_option("--resolution", o->resolution,
                    "NDT cell size in m, or a coarse-to-fine list (default " + o->resolution + ")");
    sub->add_option("--coarse-stride", o->coarse_stride,
                    "levels coarser than the finest use every N-th source point (default " +
                        std::to_string(o->coarse_stride) + ")");
    sub->add_flag("--no-verify", o->no_verify,
                  "skip the second start from 1 m / 5 deg away that checks the result");
    sub->add_option("--guess", o->guess, "initial guess x,y,z,roll,pitch,yaw (m, deg)");
    sub->add_option("--neighbors", o->neighbors,
                    "cells scored per point: direct1|direct7|direct27|radius (default direct1)");
    sub->add_option("--threads", o->threads, "worker threads (result identical for any count)");
    sub->add_option("--voxel", o->voxel, "voxel downsampling of both clouds in m (0 = off)");
    sub->add_option("--epsilon", o->epsilon, "transformation epsilon")->capture_default_str();
    sub->add_option("--step", o->step, "line-search step bound in m")->capture_default_str();
    sub->add_option("--max-iterations", o->max_iterations, "per resolution")->capture_default_str();
    sub->add_option("--gt", o->gt,
                    "ground-truth T_target_source (4x4 text): adds translation/rotation error");
    sub->add_option("--min-points", o->min_points, "points needed for a cell")->capture_default_str();
    sub->add_option("--eigen-ratio", o->eigen_ratio, "covariance eigenvalue floor relative to the largest")
        ->capture_default_str();
    sub->add_option("--outlier-ratio", o->outlier_ratio, "uniform outlier share")->capture_default_str();
    return [o] { return runRegister(*o); };
}

}  // namespace ndtslam::app
