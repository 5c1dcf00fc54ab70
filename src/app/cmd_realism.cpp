// `ndtslam realism REAL SIM`: per-scan statistics of a real and a simulated sequence side by
// side (sim/realism.hpp), as a Markdown table on stdout and, with --out, realism.md and
// realism.json.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/sim/realism.hpp"
#include "output.hpp"

namespace ndtslam::app {

namespace {

struct RealismOptions {
    std::string real, simulated, out;
    std::size_t scans = sim::RealismConfig{}.scans, real_from = 0, sim_from = 0;
    double voxel = sim::RealismConfig{}.voxel;
    bool quiet = false;
};

std::string number(double v) { return eval::formatStatistic(v); }

std::string markdown(const std::vector<sim::RealismRow>& rows, const RealismOptions& o) {
    std::ostringstream md;
    md << "| statistic (per scan or step) | real median | real p10-p90 | simulated median | "
          "simulated p10-p90 | "
          "simulated / real | tolerance | within |\n|---|---:|---:|---:|---:|---:|---:|---|\n";
    for (const sim::RealismRow& r : rows)
        md << "| " << r.statistic << " | " << number(r.real.median) << " | " << number(r.real.p10)
           << "-" << number(r.real.p90) << " | " << number(r.simulated.median) << " | "
           << number(r.simulated.p10) << "-" << number(r.simulated.p90) << " | "
           << (r.real.median != 0.0 ? number(r.simulated.median / r.real.median)
                                    : std::string("n/a"))
           << " | " << r.toleranceText() << " | " << r.verdict() << " |\n";
    md << "\nreal: " << o.real << "; simulated: " << o.simulated << "; " << o.scans
       << " scans of each (the real from scan " << o.real_from << ", the simulated from scan "
       << o.sim_from << ")"
       << (o.voxel > 0.0 ? ", both downsampled to " + number(o.voxel) + " m voxels" : std::string())
       << ".\n";
    int within = 0, checked = 0;
    for (const sim::RealismRow& r : rows)
        if (r.tolerance.kind != sim::RealismTolerance::Kind::None) ++checked, within += r.within();
    md << within << " of " << checked << " statistics within their tolerance.\n";
    return md.str();
}

nlohmann::ordered_json toJson(const std::vector<sim::RealismRow>& rows) {
    auto spread = [](const eval::Spread& s) {
        auto v = [](double x) {
            return std::isnan(x) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(x);
        };
        return nlohmann::ordered_json{
            {"median", v(s.median)}, {"p10", v(s.p10)}, {"p90", v(s.p90)}, {"mean", v(s.mean)}};
    };
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const sim::RealismRow& r : rows)
        j.push_back({{"statistic", r.statistic},
                     {"real", spread(r.real)},
                     {"simulated", spread(r.simulated)},
                     {"tolerance", r.toleranceText()},
                     {"within", r.within()}});
    return j;
}

// The first scan an option asks for must be in the sequence.
void requireScan(const char* option, std::size_t first, const io::ScanSequence& scans) {
    if (first >= scans.size())
        throw Error(option, "is past the sequence's last scan (" + std::to_string(scans.size()) +
                                " scans)");
}

int runRealism(const RealismOptions& o) {
    if (o.real.empty() || o.simulated.empty())
        throw Error("REAL SIM", "two sequence folders are required");
    if (o.scans < 2) throw Error("--scans", "must be at least 2");
    sim::RealismConfig c;
    c.scans = o.scans;
    if (!(o.voxel >= 0.0)) throw Error("--voxel", "must be >= 0 m (0 = as read)");
    c.voxel = o.voxel;
    const io::Trajectory real_gt = sim::folderGroundTruth(o.real),
                         sim_gt = sim::folderGroundTruth(o.simulated);
    const auto real = openScans(o.real), simulated = openScans(o.simulated);
    requireScan("--real-from", o.real_from, *real);
    requireScan("--sim-from", o.sim_from, *simulated);
    const std::vector<sim::RealismRow> rows = sim::compareRealism(
        sim::sequenceStats(*real, real_gt, c, o.real_from),
        sim::sequenceStats(*simulated, sim_gt, c, o.sim_from), c);
    const std::string md = markdown(rows, o);
    if (!o.out.empty())
        io::writeFilesAtomically(
            o.out, {{"realism.md", md}, {"realism.json", toJson(rows).dump(2) + "\n"}});
    if (!o.quiet) std::cout << md;
    return 0;
}

}  // namespace

Action addRealismCommand(CLI::App& app) {
    auto o = std::make_shared<RealismOptions>();
    CLI::App* sub = app.add_subcommand("realism",
                                       "Compare the scans of a real and a simulated sequence "
                                       "(shape, degeneracy, NDT step errors)");
    sub->add_option("REAL", o->real,
                    "real sequence folder with ground truth (KITTI layout, or with gt.tum)");
    sub->add_option("SIM", o->simulated, "simulated sequence folder (ndtslam simulate)");
    sub->add_option("--scans", o->scans, "the first this many scans of each")
        ->capture_default_str();
    sub->add_option("--real-from", o->real_from,
                    "first real scan used (past a stretch where the reference is in doubt)")
        ->capture_default_str();
    sub->add_option("--sim-from", o->sim_from,
                    "first simulated scan used (a drive starts from rest; 120: at speed)")
        ->capture_default_str();
    sub->add_option("--voxel", o->voxel, "m: downsample both before the statistics (0 = as read)")
        ->capture_default_str();
    sub->add_option("--out", o->out, "folder for realism.md and realism.json");
    sub->add_flag("--quiet", o->quiet, "no table on stdout");
    return [o] { return runRealism(*o); };
}

}  // namespace ndtslam::app
