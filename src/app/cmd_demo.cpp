// `ndtslam demo`: the paper's six-scenario study end to end, plus the shipped real sequence.
// It drives this same executable's commands (simulate, run, eval, skyplot) as child processes,
// so every number in the report is what a user gets from those commands; each step is cached
// by its exact command line.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/sim/scenario.hpp"
#include "report.hpp"
#include "steps.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;

namespace {

struct DemoOptions {
    std::string out = "demo-out", data = dataFolder();
    bool quick = false, quiet = false;
    int jobs = 2;
};

// The steps of one sequence: SLAM in both modes, evaluation (and for simulations first the
// simulation and afterwards the urbanization along the route).
std::vector<Step> sequenceSteps(const std::string& name, const std::string& dir, const std::string& input,
                                const std::string& gt_args, const std::string& extra_run, const std::string* sim_args,
                                const std::string* sky_args) {
    std::vector<Step> steps;
    if (sim_args) steps.push_back({name + ": simulate", *sim_args, dir + "/sim", "scenario.json"});
    for (const std::string mode : {"paper", "default"}) {
        // The paper did not correct motion distortion; ndtslam's default mode does.
        const std::string deskew = mode == "default" ? " --deskew cw" : "";
        steps.push_back({name + ": run --mode " + mode,
                         "run " + quote(input) + " --mode " + mode + deskew + extra_run +
                             " --traffic --threads 1 --quiet --out " + quote(dir + "/run-" + mode),
                         dir + "/run-" + mode, "run.json"});
        steps.push_back({name + ": eval " + mode,
                         "eval --estimate " + quote(dir + "/run-" + mode + "/trajectory.tum") + gt_args +
                             " --reliability " + quote(dir + "/run-" + mode + "/reliability.csv") + " --out " +
                             quote(dir + "/eval-" + mode) + " > /dev/null",
                         dir + "/eval-" + mode, "summary.json"});
    }
    if (sky_args) steps.push_back({name + ": skyplot", *sky_args, dir + "/skyplot", "summary.json"});
    return steps;
}

int runDemo(const DemoOptions& o) {
    if (o.jobs < 1 || o.jobs > 64) throw Error("--jobs", "must be 1-64");
    if (o.data.empty())
        throw Error("--data", "no share/ndtslam/data beside the program or one folder up: give the data folder");
    const std::string published = o.data + "/paper/published_tables.csv";
    const std::string kitti = o.data + "/kitti00/seq";
    if (!fs::is_directory(kitti) || !fs::is_regular_file(published))
        throw Error(o.data, "is not ndtslam's data folder (needs kitti00/seq and paper/published_tables.csv; see --data)");
    std::error_code ec;
    fs::create_directories(o.out + "/scenarios", ec);
    if (ec) throw Error(o.out, "cannot create output folder: " + ec.message());
    const std::string out = fs::absolute(o.out).string();

    // Work list: one list of steps per sequence; sequences run in parallel, steps in order.
    std::vector<std::vector<Step>> work;
    std::vector<ReportScenario> report;
    const double quick_s = 20.0;
    for (const std::string& name : sim::presetNames()) {
        const sim::ScenarioConfig c = sim::scenarioPreset(name);
        const std::string dir = out + "/scenarios/" + name;
        fs::create_directories(dir, ec);
        const double duration = o.quick ? quick_s : c.duration;
        std::ostringstream d;
        d << duration;
        const std::string sim_args = "simulate --scenario " + name + " --seed 1 --duration " + d.str() +
                                     " --no-scans --quiet --out " + quote(dir + "/sim");
        char origin[96];
        std::snprintf(origin, sizeof(origin), "%.7f,%.7f,%.3f", c.origin_lat, c.origin_lon, c.origin_h);
        const std::string sky_args = "skyplot --buildings " + quote(dir + "/sim/buildings.geojson") +
                                     " --ground-field ground --origin " + origin + " --trajectory " +
                                     quote(dir + "/sim/gt.tum") + " --out " + quote(dir + "/skyplot") + " > /dev/null";
        std::ostringstream radius;
        radius << " --traffic-radius " << c.count_radius;  // count where the simulator counts
        work.push_back(sequenceSteps(name, dir, dir + "/sim", " --gt " + quote(dir + "/sim/gt.tum"), radius.str(),
                                     &sim_args, &sky_args));
        report.push_back({name, dir, true});
    }
    {
        const std::string dir = out + "/real/kitti00";
        fs::create_directories(dir, ec);
        const std::string gt = " --gt " + quote(kitti + "/poses.txt") + " --gt-format kitti --gt-calib " +
                               quote(kitti + "/calib.txt") + " --gt-times " + quote(kitti + "/times.txt") + " --align none";
        work.push_back(sequenceSteps("kitti00", dir, kitti, gt, " --vertical-correction 0.22", nullptr, nullptr));
        report.push_back({"kitti00", dir, false});
    }
    // The calibration study: more drives of every scenario in default mode, other
    // seeds, 60 s each; `calibrate` fits the bounds on half the seeds and checks them on the
    // other half, then the other way round, so every drive is held out once.
    // Seeds 13-18: default mode's shipped radius was fitted on seeds 1-12, so it is held out too.
    const std::vector<int> seeds_a = o.quick ? std::vector<int>{13} : std::vector<int>{13, 14, 15};
    const std::vector<int> seeds_b = o.quick ? std::vector<int>{14} : std::vector<int>{16, 17, 18};
    const double cal_s = o.quick ? quick_s : 60.0;
    auto calDir = [&out](const std::string& name, int seed) { return out + "/calibration/" + name + "-s" + std::to_string(seed); };
    auto calPairs = [&](const std::vector<int>& seeds, const std::string& flag) {  // --pair/--holdout R,E,G ...
        std::string args;
        for (int seed : seeds)
            for (const std::string& name : sim::presetNames()) {
                const std::string dir = calDir(name, seed);
                args += " " + flag + " " + quote(dir + "/run") + "," + quote(dir + "/eval") + "," + name.substr(0, name.find('-'));
            }
        return args;
    };
    for (const std::vector<int>* seeds : {&seeds_a, &seeds_b})
        for (int seed : *seeds)
            for (const std::string& name : sim::presetNames()) {
                const std::string label = name + " seed " + std::to_string(seed);
                const std::string dir = calDir(name, seed);
                fs::create_directories(dir, ec);
                std::ostringstream d;
                d << cal_s;
                work.push_back({{label + ": simulate",
                                 "simulate --scenario " + name + " --seed " + std::to_string(seed) + " --duration " +
                                     d.str() + " --no-scans --quiet --out " + quote(dir + "/sim"),
                                 dir + "/sim", "scenario.json"},
                                {label + ": run --mode default",
                                 "run " + quote(dir + "/sim") + " --mode default --deskew cw --threads 1 --quiet --out " +
                                     quote(dir + "/run"),
                                 dir + "/run", "run.json"},
                                {label + ": eval",
                                 "eval --estimate " + quote(dir + "/run/trajectory.tum") + " --gt " +
                                     quote(dir + "/sim/gt.tum") + " --reliability " + quote(dir + "/run/reliability.csv") +
                                     " --out " + quote(dir + "/eval") + " > /dev/null",
                                 dir + "/eval", "summary.json"}});
            }
    std::vector<Step> fits;
    std::vector<ReportCalibration> calibration;
    auto seedList = [](const std::vector<int>& v) {
        std::string t;
        for (int x : v) t += (t.empty() ? "" : ",") + std::to_string(x);
        return t;
    };
    for (int k = 0; k < 2; ++k) {
        const std::vector<int>& fit = k == 0 ? seeds_a : seeds_b;
        const std::vector<int>& held = k == 0 ? seeds_b : seeds_a;
        const std::string dir = out + "/calibration/fit-seeds-" + seedList(fit);
        fits.push_back({"calibrate on seeds " + seedList(fit),
                        "calibrate" + calPairs(fit, "--pair") + calPairs(held, "--holdout") + " --out " +
                            quote(dir + "/model.yaml") + " --json " + quote(dir + "/calibrate.json"),
                        dir, "calibrate.json"});
        calibration.push_back({seedList(fit), seedList(held), dir + "/calibrate.json", cal_s,
                               calDir(sim::presetNames().front(), held.front()) + "/run/run.json"});
    }
    std::size_t total = fits.size();
    for (const auto& w : work) total += w.size();
    if (!o.quiet)
        std::cerr << "ndtslam demo: " << (o.quick ? "quick run (20 s a scenario)" : "full study (the paper's durations)")
                  << ", " << total << " steps on " << o.jobs << " jobs -> " << out << "\n";
    const auto t0 = std::chrono::steady_clock::now();
    Runner runner(selfPath(), o.quiet, total);
    std::atomic<std::size_t> next{0};
    std::mutex err_mutex;
    std::string first_error;
    auto worker = [&] {
        for (std::size_t i = next++; i < work.size(); i = next++) {
            try {
                for (const Step& s : work[i]) runner.run(s);
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(err_mutex);
                if (first_error.empty()) first_error = e.what();
            }
        }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < o.jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (!first_error.empty()) throw Error("ndtslam demo", first_error);
    for (const Step& s : fits) runner.run(s);

    std::vector<std::string> warnings;
    const auto summary = writeReport(out, report, calibration, published, o.quick, &warnings);
    for (const auto& w : warnings) std::cerr << "ndtslam demo: warning: " << w << "\n";
    if (!o.quiet) {
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << "ndtslam demo: done in " << std::fixed << std::setprecision(0) << sec << " s\n";
        for (const auto& f : summary["findings"])
            std::cerr << "  " << (f["reproduced"].is_null() ? "?  " : f["reproduced"].get<bool>() ? "yes" : "no ")
                      << "  " << f["finding"].get<std::string>() << "\n";
        std::cerr << "report: " << out << "/report.html\n";
    }
    return 0;
}

}  // namespace

Action addDemoCommand(CLI::App& app) {
    auto o = std::make_shared<DemoOptions>();
    CLI::App* sub = app.add_subcommand("demo", "The paper's six-scenario study end to end -> report.html");
    sub->add_option("--out", o->out, "output folder (default demo-out); steps already there are reused");
    sub->add_flag("--quick", o->quick, "20 s per scenario instead of the paper's durations");
    sub->add_option("--jobs", o->jobs, "sequences processed at once (default 2)");
    sub->add_option("--data", o->data, "ndtslam's data folder (default: share/ndtslam/data beside the program or one folder up)");
    sub->add_flag("--quiet", o->quiet, "no progress lines");
    return [o] { return runDemo(*o); };
}

}  // namespace ndtslam::app
