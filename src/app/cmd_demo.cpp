// `ndtslam demo`: the paper's six-scenario study end to end, plus the shipped real sequence.
// Its steps are this program's commands (simulate, run, eval, skyplot, calibrate), run in this
// process on --jobs threads, so every number in the report is what a user gets from those
// commands; each step is cached by its exact command line.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "ndtslam/report/viewer.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"
#include "ndtslam/report/report.hpp"
#include "ndtslam/sim/scenario.hpp"
#include "steps.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;

namespace {

struct DemoOptions {
    std::string out = "demo-out", data = dataFolder();
    bool quick = false, quiet = false;
    int jobs = 2;
};

constexpr double kQuickSeconds = 20.0;

std::string text(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

Step simulateStep(const std::string& label, const std::string& scenario, int seed, double seconds,
                  const std::string& dir) {
    return {label + ": simulate",
            {"simulate", "--scenario", scenario, "--seed", std::to_string(seed), "--duration",
             text(seconds), "--no-scans", "--quiet", "--out", dir + "/sim"},
            dir + "/sim",
            "scenario.json"};
}

Step evalStep(const std::string& label, const std::string& run, const std::vector<std::string>& gt,
              const std::string& out) {
    std::vector<std::string> a = {"eval", "--estimate", run + "/trajectory.tum"};
    a.insert(a.end(), gt.begin(), gt.end());
    a.insert(a.end(), {"--reliability", run + "/reliability.csv", "--quiet", "--out", out});
    return {label, a, out, "summary.json"};
}

// The steps of one sequence: SLAM in both modes and their evaluations, for a simulation first
// the simulation and afterwards the urbanization along the route.
std::vector<Step> sequenceSteps(const std::string& name, const std::string& dir,
                                const std::string& input, const std::vector<std::string>& gt,
                                const std::vector<std::string>& extra_run) {
    std::vector<Step> steps;
    for (const std::string mode : {"paper", "default"}) {
        std::vector<std::string> a = {"run", input, "--mode", mode};
        // The paper did not correct motion distortion; ndtslam's default mode does.
        if (mode == "default") a.insert(a.end(), {"--deskew", "cw"});
        a.insert(a.end(), extra_run.begin(), extra_run.end());
        a.insert(a.end(),
                 {"--traffic", "--threads", "1", "--quiet", "--out", dir + "/run-" + mode});
        steps.push_back({name + ": run --mode " + mode, a, dir + "/run-" + mode, "run.json"});
        steps.push_back(
            evalStep(name + ": eval " + mode, dir + "/run-" + mode, gt, dir + "/eval-" + mode));
    }
    // The 3D view of the default-mode run (left out, with the report saying nothing of it, in a
    // build that could not fetch three.js).
    if (!report::findThreeDir(selfPath()).empty())
        steps.push_back({name + ": view",
                         {"view", dir + "/run-default", "--eval", dir + "/eval-default", "--out",
                          dir + "/view/view.html"},
                         dir + "/view",
                         "view.html"});
    return steps;
}

std::vector<Step> scenarioSteps(const std::string& name, const std::string& dir, bool quick) {
    const sim::ScenarioConfig c = sim::scenarioPreset(name);
    std::vector<Step> steps = {
        simulateStep(name, name, 1, quick ? kQuickSeconds : c.duration, dir)};
    // Count vehicles where the simulator counts them.
    const std::vector<Step> seq =
        sequenceSteps(name, dir, dir + "/sim", {"--gt", dir + "/sim/gt.tum"},
                      {"--traffic-radius", text(c.count_radius)});
    steps.insert(steps.end(), seq.begin(), seq.end());
    char origin[96];
    std::snprintf(origin, sizeof(origin), "%.7f,%.7f,%.3f", c.origin_lat, c.origin_lon, c.origin_h);
    steps.push_back({name + ": skyplot",
                     {"skyplot", "--buildings", dir + "/sim/buildings.geojson", "--ground-field",
                      "ground", "--origin", origin, "--trajectory", dir + "/sim/gt.tum", "--quiet",
                      "--out", dir + "/skyplot"},
                     dir + "/skyplot",
                     "summary.json"});
    return steps;
}

std::vector<Step> kittiSteps(const std::string& kitti, const std::string& dir) {
    const std::vector<std::string> gt = {"--gt",       kitti + "/poses.txt", "--gt-format",
                                         "kitti",      "--gt-calib",         kitti + "/calib.txt",
                                         "--gt-times", kitti + "/times.txt", "--align",
                                         "none"};
    return sequenceSteps("kitti00", dir, kitti, gt, {"--vertical-correction", "0.22"});
}

// The simulator against real scans: the kitti-residential street at speed (scans 120-179)
// against the included KITTI 00 frames from frame 13, with KITTI's sensor. On frames 0-12
// the scans contradict KITTI's reference (docs/simulator.md), which would be compared instead.
std::vector<Step> realismSteps(const std::string& kitti, const std::string& dir) {
    return {{"realism: simulate",
             {"simulate", "--scenario", sim::kRealismScenario, "--seed", "1", "--duration", "18",
              "--no-scans", "--quiet", "--out", dir + "/sim"},
             dir + "/sim",
             "scenario.json"},
            {"realism: compare with KITTI 00",
             {"realism", kitti, dir + "/sim", "--scans", "60", "--real-from", "13", "--sim-from", "120",
              "--voxel", "0.2", "--quiet", "--out", dir + "/compare"},
             dir + "/compare",
             "realism.json"}};
}

// The calibration study: more drives of every scenario in default mode, other seeds, 60 s each;
// `calibrate` fits the bounds on half the seeds and checks them on the other half, then the
// other way round, so every drive is held out once. Seeds 13-18: default mode's shipped radius
// was fitted on seeds 1-12, so it is held out too.
struct CalibrationPlan {
    std::vector<int> seeds_a, seeds_b;
    double seconds = 60.0;
    std::string root;
    std::string drive(const std::string& name, int seed) const {
        return root + "/" + name + "-s" + std::to_string(seed);
    }
};

std::vector<Step> calibrationDriveSteps(const CalibrationPlan& plan, const std::string& name,
                                        int seed) {
    const std::string label = name + " seed " + std::to_string(seed), dir = plan.drive(name, seed);
    return {simulateStep(label, name, seed, plan.seconds, dir),
            {label + ": run --mode default",
             {"run", dir + "/sim", "--mode", "default", "--deskew", "cw", "--threads", "1",
              "--quiet", "--out", dir + "/run"},
             dir + "/run",
             "run.json"},
            evalStep(label + ": eval", dir + "/run", {"--gt", dir + "/sim/gt.tum"}, dir + "/eval")};
}

std::string seedList(const std::vector<int>& v) {
    std::string t;
    for (int x : v) t += (t.empty() ? "" : ",") + std::to_string(x);
    return t;
}

// The two fits (each set of seeds fitted, the other held out) and what the report reads of them.
std::vector<Step> fitSteps(const CalibrationPlan& plan, std::vector<report::CalibrationFit>& fits) {
    std::vector<Step> steps;
    for (int k = 0; k < 2; ++k) {
        const std::vector<int>& fit = k == 0 ? plan.seeds_a : plan.seeds_b;
        const std::vector<int>& held = k == 0 ? plan.seeds_b : plan.seeds_a;
        const std::string dir = plan.root + "/fit-seeds-" + seedList(fit);
        std::vector<std::string> a = {"calibrate"};
        for (const auto& [seeds, flag] : {std::pair{&fit, "--pair"}, std::pair{&held, "--holdout"}})
            for (int seed : *seeds)
                for (const std::string& name : sim::presetNames()) {
                    const std::string d = plan.drive(name, seed);
                    a.insert(a.end(),
                             {flag, d + "/run," + d + "/eval," + name.substr(0, name.find('-'))});
                }
        a.insert(a.end(),
                 {"--quiet", "--out", dir + "/model.yaml", "--json", dir + "/calibrate.json"});
        steps.push_back({"calibrate on seeds " + seedList(fit), a, dir, "calibrate.json"});
        fits.push_back({seedList(fit), seedList(held), dir + "/calibrate.json", plan.seconds,
                        plan.drive(sim::presetNames().front(), held.front()) + "/run/run.json"});
    }
    return steps;
}

// Runs the sequences on `jobs` threads, each sequence's steps in order.
void runSequences(const std::vector<std::vector<Step>>& work, int jobs, Runner& runner) {
    std::atomic<std::size_t> next{0};
    std::mutex err_mutex;
    std::string first_error;
    auto worker = [&] {
        for (std::size_t i = next++; i < work.size() && !stopRequested(); i = next++) {
            try {
                for (const Step& s : work[i]) runner.run(s);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(err_mutex);
                if (first_error.empty()) first_error = e.what();
            }
        }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (stopRequested()) throw Interrupted(kResumeHint);
    if (!first_error.empty()) throw Error("ndtslam demo", first_error);
}

void printOutcome(const nlohmann::ordered_json& summary, const std::string& out, double seconds) {
    std::cerr << "ndtslam demo: done in " << std::fixed << std::setprecision(0) << seconds
              << " s\n";
    for (const auto& f : summary["findings"])
        std::cerr << "  "
                  << (f["reproduced"].is_null()     ? "?  "
                      : f["reproduced"].get<bool>() ? "yes"
                                                    : "no ")
                  << "  " << f["finding"].get<std::string>() << "\n";
    std::cerr << "report: " << out << "/report.html\n";
}

int runDemo(const DemoOptions& o) {
    if (o.jobs < 1 || o.jobs > 64) throw Error("--jobs", "must be 1-64");
    if (o.data.empty())
        throw Error(
            "--data",
            "no share/ndtslam/data beside the program or one folder up: give the data folder");
    const std::string published = o.data + "/paper/published_tables.csv",
                      kitti = o.data + "/kitti00/seq";
    if (!fs::is_directory(kitti) || !fs::is_regular_file(published))
        throw Error(o.data,
                    "is not ndtslam's data folder (needs kitti00/seq and "
                    "paper/published_tables.csv; see --data)");
    std::error_code ec;
    fs::create_directories(o.out + "/scenarios", ec);
    if (ec) throw Error(o.out, "cannot create output folder: " + ec.message());
    const std::string out = fs::absolute(o.out).string();

    report::Study study{{}, {}, published, o.quick, {}};
    std::vector<std::vector<Step>>
        work;  // one list a sequence: sequences in parallel, steps in order
    for (const std::string& name : sim::presetNames()) {
        work.push_back(scenarioSteps(name, out + "/scenarios/" + name, o.quick));
        study.scenarios.push_back({name, out + "/scenarios/" + name, true});
    }
    work.push_back(kittiSteps(kitti, out + "/real/kitti00"));
    study.scenarios.push_back({"kitti00", out + "/real/kitti00", false});
    work.push_back(realismSteps(kitti, out + "/realism"));
    study.realism = out + "/realism/compare/realism.json";
    CalibrationPlan plan{o.quick ? std::vector<int>{13} : std::vector<int>{13, 14, 15},
                         o.quick ? std::vector<int>{14} : std::vector<int>{16, 17, 18},
                         o.quick ? kQuickSeconds : 60.0, out + "/calibration"};
    for (const std::vector<int>* seeds : {&plan.seeds_a, &plan.seeds_b})
        for (int seed : *seeds)
            for (const std::string& name : sim::presetNames())
                work.push_back(calibrationDriveSteps(plan, name, seed));
    const std::vector<Step> fits = fitSteps(plan, study.calibration);

    std::size_t total = fits.size();
    for (const auto& w : work) total += w.size();
    if (!o.quiet)
        std::cerr << "ndtslam demo: "
                  << (o.quick ? "quick run (20 s a scenario)"
                              : "full study (the paper's durations)")
                  << ", " << total << " steps on " << o.jobs << " jobs -> " << out << "\n";
    const auto t0 = std::chrono::steady_clock::now();
    Runner runner(o.quiet, total);
    runSequences(work, o.jobs, runner);
    for (const Step& s : fits) runner.run(s);

    std::vector<std::string> warnings;
    const auto summary = report::writeReport(out, study, warnings);
    for (const auto& w : warnings) std::cerr << "ndtslam demo: warning: " << w << "\n";
    if (!o.quiet)
        printOutcome(summary, out,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
}

}  // namespace

Action addDemoCommand(CLI::App& app) {
    auto o = std::make_shared<DemoOptions>();
    CLI::App* sub =
        app.add_subcommand("demo", "The paper's six-scenario study end to end -> report.html");
    sub->add_option("--out", o->out,
                    "output folder (default demo-out); steps already there are reused");
    sub->add_flag("--quick", o->quick, "20 s per scenario instead of the paper's durations");
    sub->add_option("--jobs", o->jobs, "sequences processed at once (default 2)");
    sub->add_option(
        "--data", o->data,
        "ndtslam's data folder (default: share/ndtslam/data beside the program or one folder up)");
    sub->add_flag("--quiet", o->quiet, "no progress lines");
    return [o] { return runDemo(*o); };
}

}  // namespace ndtslam::app
