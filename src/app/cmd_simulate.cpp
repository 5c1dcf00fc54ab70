// `ndtslam simulate`: one of the paper's six scenarios as a sequence folder with ground truth.
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "progress.hpp"

namespace ndtslam::app {

namespace {

struct SimulateOptions {
    std::string scenario, out;
    std::uint64_t seed = 1;
    double duration = NAN;  // NAN: the preset's
    bool no_distortion = false, no_scans = false, quiet = false, list = false;
};

int runSimulate(const SimulateOptions& o) {
    if (o.list) {
        for (const auto& n : sim::presetNames()) {
            const sim::ScenarioConfig c = sim::scenarioPreset(n);
            std::cout << n << "  " << c.duration << " s\n";
        }
        return 0;
    }
    if (o.scenario.empty()) throw Error("--scenario", "is required (see --list)");
    if (o.out.empty()) throw Error("--out", "is required");
    sim::ScenarioConfig c = sim::scenarioPreset(o.scenario);
    c.seed = o.seed;
    if (!std::isnan(o.duration)) {
        if (!(o.duration > 0.0) || o.duration > 4000.0) throw Error("--duration", "must be in (0, 4000] seconds");
        c.duration = o.duration;
    }
    c.lidar.distortion = !o.no_distortion;
    const sim::Scenario sc = sim::makeScenario(c);
    Progress progress(std::size_t(sc.scans()), o.quiet);
    sim::writeSimulation(sc, o.out, !o.no_scans, [&](int done, int) { progress.update(std::size_t(done)); });
    progress.finish();
    if (!o.quiet)
        std::cerr << "ndtslam simulate: " << o.scenario << ", " << sc.scans() << " scans, "
                  << sc.city.buildings.size() << " buildings, " << sc.actors.size()
                  << " other vehicles -> " << o.out << "\n";
    return 0;
}

}  // namespace

Action addSimulateCommand(CLI::App& app) {
    auto o = std::make_shared<SimulateOptions>();
    CLI::App* sub = app.add_subcommand("simulate", "Synthetic HDL-32E drive of one of the paper's six scenarios");
    sub->add_option("--scenario", o->scenario, "exp1-sparse-normal ... exp6-suburban-dense (--list)");
    sub->add_option("--out", o->out, "output sequence folder");
    sub->add_option("--seed", o->seed, "random seed (default 1): same seed, same files");
    sub->add_option("--duration", o->duration, "seconds (default: the paper's duration)");
    sub->add_flag("--no-distortion", o->no_distortion, "every firing at the sweep's mid time");
    sub->add_flag("--no-scans", o->no_scans,
                  "leave out velodyne/ (~1 MB a scan): `ndtslam run` ray casts the scans again");
    sub->add_flag("--list", o->list, "list the scenarios");
    sub->add_flag("--quiet", o->quiet, "no progress line");
    return [o] { return runSimulate(*o); };
}

}  // namespace ndtslam::app
