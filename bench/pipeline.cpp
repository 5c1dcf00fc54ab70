// bench/pipeline SEQUENCE [GT_POSES CALIB]: the whole `ndtslam run` pipeline in both modes on one
// sequence (KITTI layout, or a simulation folder from `ndtslam simulate`, whose gt.tum is used
// and whose scans are deskewed as `run --deskew cw` does), timed by stage, with drift against
// the ground truth when there is one. Default mode runs twice, with the moving-object filter
// (as shipped) and without it (`run --keep-moving`), and the filter's cost per scan is printed.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <string>

#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/graph/slam.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "ndtslam/urban/moving_filter.hpp"

using namespace ndtslam;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: pipeline SEQUENCE [GT_POSES CALIB] [--kitti] [--threads N]\n");
        return 2;
    }
    const std::string dir = argv[1];
    std::string gt_path, calib;
    bool kitti = false;
    int threads = 1;
    for (int a = 2; a < argc; ++a) {
        const std::string s = argv[a];
        if (s == "--kitti") kitti = true;
        else if (s == "--threads" && a + 1 < argc) threads = std::stoi(argv[++a]);
        else if (gt_path.empty()) gt_path = s;
        else calib = s;
    }
    try {
        const bool simulated = sim::isReplayFolder(dir) || std::ifstream(dir + "/scenario.json").good();
        auto seq = sim::isReplayFolder(dir) ? sim::openReplay(dir) : io::openSequence(dir);
        std::vector<PointCloud> scans;  // loaded up front: I/O is not what is measured
        for (std::size_t i = 0; i < seq->size(); ++i) scans.push_back(seq->load(i));
        std::printf("%zu scans from %s%s, %d thread(s)\n", scans.size(), dir.c_str(),
                    kitti ? " (KITTI corrections)" : "", threads);
        std::printf("%-12s %9s %9s %8s %9s %9s %8s %8s %9s %9s\n", "mode", "scans/s", "ms/scan",
                    "x10Hz", "pre ms", "ndt ms", "map ms", "graph ms", "ATE m", "final %");
        struct Variant {
            odometry::Mode mode;
            bool keep_moving;
            const char* name;
        };
        double ms_keep = 0.0, ms_filter = 0.0;
        for (const Variant& v : {Variant{odometry::Mode::Paper, false, "paper"},
                                 Variant{odometry::Mode::Default, true, "default-keep"},
                                 Variant{odometry::Mode::Default, false, "default"}}) {
            const odometry::Mode mode = v.mode;
            graph::SlamConfig cfg = graph::SlamConfig::forMode(mode);
            if (v.keep_moving) cfg.odometry.remove_moving = false;
            cfg.odometry.ndt.num_threads = threads;
            if (kitti) {
                cfg.odometry.vertical_correction_deg = 0.22;
                cfg.odometry.deskew_azimuth = -1;
            }
            if (simulated && mode == odometry::Mode::Default) cfg.odometry.deskew_azimuth = -1;
            graph::Slam slam(cfg);
            if (cfg.odometry.remove_moving) slam.setPointFilter(urban::odometryMovingFilter(cfg.odometry.voxel));
            double pre = 0, reg = 0, map = 0;
            const auto t0 = std::chrono::steady_clock::now();
            // As `ndtslam run`: with 2+ threads the next scan is prepared while this one is matched.
            const std::launch policy = threads > 1 ? std::launch::async : std::launch::deferred;
            auto prepare = [&slam, &scans](std::size_t i) { return slam.odometry().prepare(scans[i]); };
            std::future<odometry::PreparedScan> next = std::async(policy, prepare, std::size_t(0));
            for (std::size_t i = 0; i < scans.size(); ++i) {
                const odometry::PreparedScan p = next.get();
                if (i + 1 < scans.size()) next = std::async(policy, prepare, i + 1);
                const auto s = slam.process(seq->time(i), scans[i], &p);
                pre += s.preprocess_ms, reg += s.register_ms, map += s.map_ms;
            }
            slam.finish();
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                              double(scans.size());
            double ate = -1, final_pct = -1;
            if (!gt_path.empty() || simulated) {
                const io::Trajectory gt = simulated ? io::readTum(dir + "/gt.tum")
                                                    : io::readKittiPoses(gt_path, calib, dir + "/times.txt");
                io::Trajectory est;
                for (std::size_t i = 0; i < scans.size(); ++i) est.push_back({seq->time(i), slam.optimized()[i]});
                eval::EvalConfig ec;
                ec.alignment = simulated ? eval::Alignment::Initial : eval::Alignment::None;
                const auto r = eval::evaluate(est, gt, ec);
                double len = 0;
                for (std::size_t i = 1; i < r.epochs.size(); ++i) len += (r.epochs[i].p_gt - r.epochs[i - 1].p_gt).norm();
                ate = r.ate_rmse_m;
                final_pct = 100.0 * r.epochs.back().error_3d / len;
                if (r.kitti_t_err_pct) std::printf("  KITTI metric: %.2f %% / %.3f deg/100m\n", *r.kitti_t_err_pct, *r.kitti_r_err_deg_per_100m);
            }
            const double n = double(scans.size());
            if (mode == odometry::Mode::Default) (v.keep_moving ? ms_keep : ms_filter) = ms;
            std::printf("%-12s %9.1f %9.2f %8.1f %9.2f %9.2f %8.2f %8.2f %9.3f %9.2f\n", v.name, 1000.0 / ms, ms, 100.0 / ms, pre / n, reg / n,
                        map / n, (slam.graph_ms + slam.loop_ms) / n, ate, final_pct);
        }
        std::printf("moving-object filter: %+.0f %% per scan (default %.2f ms against default-keep %.2f ms, this run)\n",
                    100.0 * (ms_filter / ms_keep - 1.0), ms_filter, ms_keep);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "pipeline: %s\n", e.what());
        return 2;
    }
    return 0;
}
