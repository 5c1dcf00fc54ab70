#pragma once
// `ndtslam view`: one self-contained HTML file with a WebGL (three.js) view of a run: the map,
// the optimised trajectory (coloured by the 3D error when an eval folder is given, with the
// ground truth beside it), the keyframes, the loop closures, the 95 % radius as discs, and the
// scans whose match is not reliable or degenerate marked.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace ndtslam::report {

struct ViewerPose {
    double t = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double radius95_m = 0.0;
    bool reliable = true, degenerate = false, keyframe = false;
    std::optional<double> error_3d_m;  // with an eval folder
};

struct ViewerData {
    std::vector<Eigen::Vector3f> map;  // at most the budget, every k-th point of map.pcd
    std::vector<ViewerPose> poses;
    std::vector<Eigen::Vector3d> truth;  // the ground truth in the run's frame (with eval)
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loops;  // accepted loop edges
    std::vector<std::string> notes;  // shown in the page: what is missing or decimated
};

// Reads RUN_DIR (trajectory.tum, reliability.csv, loops.csv, map.pcd) and, when given, EVAL_DIR
// (errors.csv: the ground truth is moved into the run's frame by the rigid fit of eval's
// estimate onto the run's trajectory). Throws Error naming the file for a missing or bad one.
ViewerData loadViewerData(const std::string& run_dir, const std::optional<std::string>& eval_dir,
                          std::size_t max_map_points);

// The page: three.js (three.core.js, three.module.js, OrbitControls.js from `three_dir`)
// embedded, so that it opens from disk with no network. Throws Error when they are missing.
std::string viewerHtml(const ViewerData& data, const std::string& three_dir, const std::string& title);

// Where the three.js files are: $NDTSLAM_THREE_DIR, the build's copy, or the install's
// share/ndtslam/three beside the program; "" when none has them.
std::string findThreeDir(const std::string& program_path);

}  // namespace ndtslam::report
