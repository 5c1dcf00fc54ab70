// bench/pipeline SEQUENCE [GT_POSES CALIB] [--threads N] [--kiss KISS_RUN]: the whole
// `ndtslam run` pipeline in both modes on one sequence (KITTI layout, or a simulation folder
// from `ndtslam simulate`, whose gt.tum is used), timed by stage, with drift against the ground
// truth when there is one. Default mode gets the sensor preset `run` guesses (--sensor auto);
// it runs twice, with the moving-object filter (as shipped) and without it (`--keep-moving`).
// With --kiss (the runner ../shared/baselines/kiss-icp/build.sh builds) KISS-ICP runs on the
// same scans in the same run, and the ratios of time and ATE are printed.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <optional>
#include <string>

#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/graph/slam.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/odometry/sensor.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "ndtslam/urban/moving_filter.hpp"

using namespace ndtslam;

namespace {

struct Options {
    std::string dir, gt_path, calib, kiss;
    int threads = 1;
};

struct Input {
    std::unique_ptr<io::ScanSequence> seq;
    std::vector<PointCloud> scans;  // loaded up front: I/O is not what is measured
    std::optional<io::Trajectory> gt;
    bool simulated = false;
};

struct Score {
    double ate_initial = -1, ate_se3 = -1, final_pct = -1;
};

Score score(const Input& in, const io::Trajectory& est) {
    Score s;
    if (!in.gt) return s;
    eval::EvalConfig ec;
    // KITTI's ground truth and both estimates start at the identity.
    ec.alignment = in.simulated ? eval::Alignment::Initial : eval::Alignment::None;
    const auto r = eval::evaluate(est, *in.gt, ec);
    double len = 0;
    for (std::size_t i = 1; i < r.epochs.size(); ++i)
        len += (r.epochs[i].p_gt - r.epochs[i - 1].p_gt).norm();
    s.ate_initial = r.ate_rmse_m;
    s.final_pct = 100.0 * r.epochs.back().error_3d / len;
    ec.alignment = eval::Alignment::SE3;
    s.ate_se3 = eval::evaluate(est, *in.gt, ec).ate_rmse_m;
    return s;
}

struct Variant {
    odometry::Mode mode;
    bool keep_moving;
    const char* name;
};

// One run of the pipeline as `ndtslam run` does it; returns ms a scan and the trajectory.
double runVariant(const Input& in, const Variant& v, int threads, io::Trajectory& est,
                  double stage_ms[4]) {
    graph::SlamConfig cfg = graph::SlamConfig::forMode(v.mode);
    if (v.keep_moving) cfg.odometry.remove_moving = false;
    cfg.odometry.ndt.num_threads = threads;
    const odometry::SensorGuess g =
        odometry::guessSensor(in.scans.front(), in.seq->kitti_layout);
    if (v.mode == odometry::Mode::Default && g.found)
        odometry::applySensorPreset(g.preset, {}, cfg.odometry);
    graph::Slam slam(cfg);
    if (cfg.odometry.remove_moving)
        slam.setPointFilter(urban::odometryMovingFilter(cfg.odometry.voxel));
    const auto t0 = std::chrono::steady_clock::now();
    // As `ndtslam run`: with 2+ threads the next scan is prepared while this one is matched.
    const std::launch policy = threads > 1 ? std::launch::async : std::launch::deferred;
    auto prepare = [&](std::size_t i) { return slam.odometry().prepare(in.scans[i]); };
    std::future<odometry::PreparedScan> next = std::async(policy, prepare, std::size_t(0));
    for (std::size_t i = 0; i < in.scans.size(); ++i) {
        const odometry::PreparedScan p = next.get();
        if (i + 1 < in.scans.size()) next = std::async(policy, prepare, i + 1);
        const auto s = slam.process(in.seq->time(i), in.scans[i], &p);
        stage_ms[0] += s.preprocess_ms, stage_ms[1] += s.register_ms, stage_ms[2] += s.map_ms;
    }
    slam.finish();
    const double n = double(in.scans.size());
    stage_ms[3] = slam.graph_ms + slam.loop_ms;
    for (int k = 0; k < 4; ++k) stage_ms[k] /= n;
    est.clear();
    for (std::size_t i = 0; i < in.scans.size(); ++i)
        est.push_back({in.seq->time(i), slam.optimized()[i]});
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
               .count() / n;
}

// KISS-ICP's runner on the same folder: ms a scan (its registration loop, scans preloaded).
double runKiss(const Options& o, const Input& in, io::Trajectory& est) {
    const std::string out = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                            "/bench_pipeline_kiss.tum";
    const std::string log = out + ".log";
    const std::string cmd = "'" + o.kiss + "' '" + o.dir + "' '" + out + "' --threads " +
                            std::to_string(o.threads) + " 2> '" + log + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("KISS-ICP runner failed: " + cmd);
    std::ifstream f(log);
    std::string line;
    double ms = -1;
    while (std::getline(f, line))
        if (line.rfind("ms_per_scan=", 0) == 0) ms = std::stod(line.substr(12));
    est = io::readTum(out);
    // The runner's times are its own; the scans are the same, so take the sequence's.
    for (std::size_t i = 0; i < est.size() && i < in.scans.size(); ++i) est[i].t = in.seq->time(i);
    return ms;
}

Options parse(int argc, char** argv) {
    Options o;
    o.dir = argv[1];
    for (int a = 2; a < argc; ++a) {
        const std::string s = argv[a];
        if (s == "--threads" && a + 1 < argc) o.threads = std::stoi(argv[++a]);
        else if (s == "--kiss" && a + 1 < argc) o.kiss = argv[++a];
        else if (o.gt_path.empty()) o.gt_path = s;
        else o.calib = s;
    }
    return o;
}

Input load(const Options& o) {
    Input in;
    in.simulated = sim::isReplayFolder(o.dir) || std::ifstream(o.dir + "/scenario.json").good();
    in.seq = sim::isReplayFolder(o.dir) ? sim::openReplay(o.dir) : io::openSequence(o.dir);
    for (std::size_t i = 0; i < in.seq->size(); ++i) in.scans.push_back(in.seq->load(i));
    if (in.simulated) in.gt = io::readTum(o.dir + "/gt.tum");
    else if (!o.gt_path.empty()) in.gt = io::readKittiPoses(o.gt_path, o.calib, o.dir + "/times.txt");
    return in;
}

void printRow(const char* name, double ms, const double stage[4], const Score& s) {
    std::printf("%-12s %9.1f %9.2f %9.2f %9.2f %8.2f %8.2f %9.3f %9.3f %9.2f\n", name,
                1000.0 / ms, ms, stage[0], stage[1], stage[2], stage[3], s.ate_initial,
                s.ate_se3, s.final_pct);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: pipeline SEQUENCE [GT_POSES CALIB] [--threads N] [--kiss KISS_RUN]\n");
        return 2;
    }
    try {
        const Options o = parse(argc, argv);
        const Input in = load(o);
        std::printf("%zu scans from %s, %d thread(s)\n", in.scans.size(), o.dir.c_str(), o.threads);
        std::printf("%-12s %9s %9s %9s %9s %8s %8s %9s %9s %9s\n", "method", "scans/s", "ms/scan",
                    "pre ms", "ndt ms", "map ms", "graph ms", "ATE m", "ATE se3", "final %");
        double ms_keep = 0.0, ms_filter = 0.0;
        Score shipped;
        for (const Variant& v : {Variant{odometry::Mode::Paper, false, "paper"},
                                 Variant{odometry::Mode::Default, true, "default-keep"},
                                 Variant{odometry::Mode::Default, false, "default"}}) {
            io::Trajectory est;
            double stage[4] = {0, 0, 0, 0};
            const double ms = runVariant(in, v, o.threads, est, stage);
            const Score s = score(in, est);
            printRow(v.name, ms, stage, s);
            if (v.mode == odometry::Mode::Default) (v.keep_moving ? ms_keep : ms_filter) = ms;
            if (v.mode == odometry::Mode::Default && !v.keep_moving) shipped = s;
        }
        std::printf("moving-object filter: %+.0f %% per scan (default %.2f ms against default-keep %.2f ms, this run)\n",
                    100.0 * (ms_filter / ms_keep - 1.0), ms_filter, ms_keep);
        if (!o.kiss.empty()) {
            io::Trajectory est;
            const double ms = runKiss(o, in, est);
            const double none[4] = {0, 0, 0, 0};
            const Score k = score(in, est);
            printRow("kiss-icp", ms, none, k);
            std::printf("default / kiss-icp, this run: time %.2fx, ATE %.2fx, ATE se3 %.2fx\n",
                        ms_filter / ms, shipped.ate_initial / k.ate_initial,
                        shipped.ate_se3 / k.ate_se3);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "pipeline: %s\n", e.what());
        return 2;
    }
    return 0;
}
