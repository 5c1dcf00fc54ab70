// bench/registration: PCL's NDT against ours on the same real pairs, settings and machine, in
// one run. Each timed call builds the target (PCL: setInputTarget) and aligns from identity.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "pcl_ndt.hpp"
#include "test_util.hpp"

using namespace ndtslam;

namespace {

// Settings at which PCL itself reaches the ground truth.
constexpr double kRes = 2.0, kEps = 1e-4, kStep = 0.1;
constexpr int kIters = 35;

struct Row {
    double ms = 0.0, err_cm = 0.0, err_deg = 0.0;
    int iterations = 0;
};
std::map<std::string, std::map<std::string, Row>> g_rows;  // pair -> method -> row

const test::ScanPair& pair(const std::string& name) {
    static std::map<std::string, test::ScanPair> cache;
    if (!cache.count(name)) cache[name] = test::loadPair(name);
    return cache[name];
}

void record(benchmark::State& state, const std::string& pair_name, const std::string& method,
            const Eigen::Isometry3d& T, int iterations) {
    const test::ScanPair& p = pair(pair_name);
    Row r;
    r.err_cm = 100.0 * translationError(T, p.T_target_source);
    r.err_deg = rad2deg(rotationError(T, p.T_target_source));
    r.iterations = iterations;
    state.counters["err_cm"] = r.err_cm;
    state.counters["err_deg"] = r.err_deg;
    state.counters["iters"] = iterations;
    g_rows[pair_name][method] = r;
}

void BM_Pcl(benchmark::State& state, std::string pair_name) {
    const test::ScanPair& p = pair(pair_name);
    bench::PclNdtSettings settings;
    settings.resolution = kRes;
    settings.step_size = kStep;
    settings.epsilon = kEps;
    settings.max_iterations = kIters;
    bench::PclNdt pcl(p.source, p.target, settings);
    std::array<double, 16> M{};
    int iters = 0;
    for (auto _ : state) M = pcl.run(iters);
    Eigen::Isometry3d T;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) T.matrix()(r, c) = M[std::size_t(4 * r + c)];
    record(state, pair_name, "pcl", T, iters);
}

void BM_Ours(benchmark::State& state, std::string pair_name, std::string method,
             ndt::NeighborSearch mode, int threads) {
    const test::ScanPair& p = pair(pair_name);
    ndt::NdtConfig cfg;
    cfg.resolution = kRes;
    cfg.transformation_epsilon = kEps;
    cfg.step_size = kStep;
    cfg.max_iterations = kIters;
    cfg.neighbors = mode;
    cfg.num_threads = threads;
    cfg.compute_residual = false;  // not part of PCL's work
    ndt::Registration reg(cfg);
    ndt::RegistrationResult r;
    for (auto _ : state) {
        reg.setTarget(p.target);
        r = reg.align(p.source);
    }
    state.counters["target_ms"] = 1e3 * r.target_time_s;
    state.counters["evals"] = r.evaluations;
    record(state, pair_name, method, r.T_target_source, r.iterations);
}

class CollectingReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs)  // adjusted time is in the run's unit (ms here)
            ms_[run.run_name.function_name] = run.GetAdjustedRealTime();
        ConsoleReporter::ReportRuns(runs);
    }
    std::map<std::string, double> ms_;
};

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> pairs = {"small_gicp", "kitti00_51_50"};
    struct Variant {
        std::string method;
        ndt::NeighborSearch mode;
        int threads;
    };
    std::vector<Variant> variants;
    for (auto m : {ndt::NeighborSearch::Direct1, ndt::NeighborSearch::Direct7,
                   ndt::NeighborSearch::Direct27, ndt::NeighborSearch::Radius})
        variants.push_back({"ours_" + ndt::toString(m), m, 1});
    for (auto m : {ndt::NeighborSearch::Direct1, ndt::NeighborSearch::Direct7,
                   ndt::NeighborSearch::Radius})
        variants.push_back({"ours_" + ndt::toString(m) + "_2threads", m, 2});
    for (const std::string& pn : pairs) {
        benchmark::RegisterBenchmark(("pcl/" + pn).c_str(), BM_Pcl, pn)
            ->Unit(benchmark::kMillisecond)->MinTime(2.0);
        for (const Variant& v : variants)
            benchmark::RegisterBenchmark((v.method + "/" + pn).c_str(), BM_Ours, pn, v.method,
                                         v.mode, v.threads)
                ->Unit(benchmark::kMillisecond)->MinTime(1.0);
    }
    benchmark::Initialize(&argc, argv);
    CollectingReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);

    // Summary: ms per registration, error against ground truth, speed-up over PCL (same run).
    std::printf("\n%-14s %-24s %9s %8s %8s %6s %8s\n", "pair", "method", "ms", "err_cm",
                "err_deg", "iters", "x PCL");
    for (const std::string& pn : pairs) {
        const auto pcl = reporter.ms_.find("pcl/" + pn);
        for (const auto& [method, row] : g_rows[pn]) {
            const auto t = reporter.ms_.find(method + "/" + pn);
            if (t == reporter.ms_.end()) continue;
            const double ratio = pcl != reporter.ms_.end() ? pcl->second / t->second : 0.0;
            std::printf("%-14s %-24s %9.2f %8.2f %8.3f %6d %8.1f\n", pn.c_str(), method.c_str(),
                        t->second, row.err_cm, row.err_deg, row.iterations, ratio);
        }
    }
    return 0;
}
