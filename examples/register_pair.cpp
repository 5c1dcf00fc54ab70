// Registers SOURCE to TARGET from identity and prints the pose and whether it can be trusted.
//   register_pair SOURCE TARGET     (.bin, .pcd or .ply)
#include <cstdio>
#include <iostream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/uncertainty/verdict.hpp"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: register_pair SOURCE TARGET\n";
        return 2;
    }
    try {
        const ndtslam::PointCloud source = ndtslam::io::readPointCloud(argv[1]);
        const ndtslam::PointCloud target = ndtslam::io::readPointCloud(argv[2]);
        // The defaults: coarse-to-fine 8, 4, 2, 1 m and a second start to check the result.
        const ndtslam::uncertainty::MatchConfig config;
        const ndtslam::uncertainty::Match m = ndtslam::uncertainty::matchClouds(
            source, target, Eigen::Isometry3d::Identity(), config);
        const Eigen::Vector3d t = m.result.T_target_source.translation();
        std::printf("translation %.4f %.4f %.4f m\n", t.x(), t.y(), t.z());
        std::printf("converged %s, reliable %s\n", m.result.converged ? "yes" : "no",
                    m.verdict.reliable ? "yes" : "no");
        if (!m.verdict.reliable) std::printf("why: %s\n", m.verdict.reasonText().c_str());
        return 0;
    } catch (const ndtslam::Error& e) {
        std::cerr << "register_pair: " << e.what() << "\n";
        return 2;
    }
}
