// Runs the pipeline (default mode) over a folder of scans and writes a TUM trajectory.
//   run_folder FOLDER OUT.tum       (KITTI layout, or *.bin / *.pcd / *.ply with times)
#include <fstream>
#include <iostream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/pipeline/pipeline.hpp"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: run_folder FOLDER OUT.tum\n";
        return 2;
    }
    try {
        const auto scans = ndtslam::io::openScans(argv[1]);
        ndtslam::pipeline::Hooks hooks;
        hooks.warning = [](const std::string& w) { std::cerr << "warning: " << w << "\n"; };
        const ndtslam::pipeline::Result r = ndtslam::pipeline::run({}, *scans, hooks);
        ndtslam::io::Trajectory tum;
        for (std::size_t k = 0; k < r.steps.size(); ++k)
            tum.push_back({r.steps[k].t, r.optimized[k]});
        ndtslam::io::writeTum(argv[2], tum);
        std::cout << r.stats.scans << " scans, " << r.stats.unreliable_matches
                  << " unreliable matches, " << r.stats.loops_accepted << " loops -> " << argv[2]
                  << "\n";
        return r.stats.unreliable_matches == 0 ? 0 : 1;
    } catch (const ndtslam::Error& e) {
        std::cerr << "run_folder: " << e.what() << "\n";
        return 2;
    }
}
