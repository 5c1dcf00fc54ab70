// `ndtslam calibrate`: fits the reliability coefficients against ground truth (the paper's C_p,
// a scale of the graph's 95 % radius, and the drift model's radius per metre travelled) on some
// runs, and checks them on held-out runs, each and pooled.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "steps.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/uncertainty/calibration.hpp"
#include "ndtslam/io/reliability_csv.hpp"

namespace ndtslam::app {

namespace {

uncertainty::CalibrationRun join(const std::string& pair) {
    const std::vector<std::string> f = io::splitCsvLine(pair);
    if (f.size() < 2 || f.size() > 3 || f[0].empty() || f[1].empty())
        throw Error("--pair", "expected RUN_DIR,EVAL_DIR[,GROUP], got '" + pair + "'");
    const std::string run = f[0], ev = f[1];
    const std::string rel_path = run + "/reliability.csv";
    std::vector<std::string> missing;
    const std::vector<io::ReliabilityRow> rel = io::readReliabilityCsv(rel_path, &missing);
    for (const char* need : {"U_t", "U_N", "U", "radius95_m", "distance_m"})
        if (std::find(missing.begin(), missing.end(), need) != missing.end())
            throw Error(rel_path, std::string("has no column '") + need + "'");
    auto err = io::readCsvColumns(ev + "/errors.csv", {"t", "error_3d_m"}, {"rpe_rot_deg"});
    uncertainty::CalibrationRun j;
    j.name = run;
    const std::string run_json = run + "/run.json";
    if (std::filesystem::exists(run_json)) uncertainty::applyRunSettings(readText(run_json), run_json, j);
    const bool has_rot = err.count("rpe_rot_deg") > 0;
    if (f.size() == 3) j.group = f[2];
    std::size_t k = 0;
    for (std::size_t i = 0; i < err["t"].size(); ++i) {
        const double t = err["t"][i];
        while (k + 1 < rel.size() && rel[k].t < t - 1e-6) ++k;
        // Every matched epoch (U > 0); each model counts those where it gives a radius, as
        // `eval` does: the graph's where radius95_m > 0, the drift model's where it is > 0.
        const io::ReliabilityRow& r = rel[k];
        if (std::abs(r.t - t) > 1e-6 || !(r.U > 0.0)) continue;
        j.err.push_back(err["error_3d_m"][i]);
        j.sqrt_u.push_back(std::sqrt(r.U));
        j.r95.push_back(r.radius95_m);
        j.dist.push_back(r.distance_m);
        j.moving.push_back(r.moving_mean);  // 0 for runs written before that column
        j.u_t.push_back(r.U_t);
        j.u_n.push_back(r.U_N);
        j.rot.push_back(has_rot ? err["rpe_rot_deg"][i] * M_PI / 180.0 : NAN);
    }
    if (j.err.empty()) throw Error(pair, "no common epochs with U > 0 (run and eval of the same drive?)");
    return j;
}

struct CalibrateOptions {
    std::vector<std::string> pairs, holdout;
    double target = 0.95;
    double floor = 0.0;  // as default mode's shipped model
    std::string model = "drift";
    std::string gain = "fit";  // the drift model's radius95_moving_gain: fit, or a number
    std::string out, json;
    bool quiet = false;
};

void checkOptions(const CalibrateOptions& o) {
    if (o.pairs.empty()) throw Error("--pair", "at least one RUN_DIR,EVAL_DIR is required");
    if (o.out.empty()) throw Error("--out", "is required");
    if (!o.json.empty() &&
        std::filesystem::path(o.json).lexically_normal() == std::filesystem::path(o.out).lexically_normal())
        throw Error("--json", "must differ from --out");
    if (!(o.target > 0.0 && o.target < 1.0)) throw Error("--target", "must be a share in (0, 1)");
    if (!(o.floor >= 0.0)) throw Error("--floor", "must be >= 0 metres");
    if (o.model != "drift" && o.model != "graph")
        throw Error("--model", "expected drift or graph, got '" + o.model + "'");
}

// --gain: "fit" (none: fitted) or a number in [-5, 5].
std::optional<double> parseGain(const std::string& gain) {
    if (gain == "fit") return std::nullopt;
    char* end = nullptr;
    const double g = std::strtod(gain.c_str(), &end);
    if (gain.empty() || *end != '\0' || !(std::abs(g) <= 5.0))
        throw Error("--gain", "expected fit or a number in [-5, 5], got '" + gain + "'");
    return g;
}

using ojson = nlohmann::ordered_json;

ojson optionalNumber(const std::optional<double>& v) { return v ? ojson(*v) : ojson(nullptr); }

std::string share(const uncertainty::BoundTally& b) {
    const std::optional<double> c = b.coverage();
    if (!c) return "-";
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << *c;
    return s.str();
}

// One row of the coverage table (JSON and markdown) for a run or a pool of runs.
struct CoverageRows {
    bool has_scale = false;  // the fit has a graph radius scale
    ojson rows = ojson::array();
    std::ostringstream table;

    void add(const std::string& name, const char* set, const uncertainty::CoverageTally& c) {
        const bool graph = c.graph && has_scale;
        const std::vector<std::pair<const char*, const uncertainty::BoundTally*>> bounds = {
            {"cp_sqrt_u_1", &c.paper_cp1},   {"cp_sqrt_u_fitted", &c.paper_fitted},
            {"cp_sqrt_u_refit", &c.paper_refit}, {"run_radius95", &c.run_radius},
            {"scaled_graph", graph ? &c.scaled_graph : nullptr}, {"drift", &c.drift}};
        ojson coverage, over;
        for (const auto& [key, b] : bounds) {
            coverage[key] = b ? optionalNumber(b->coverage()) : ojson(nullptr);
            over[key] = b ? optionalNumber(b->boundOverError()) : ojson(nullptr);
        }
        rows.push_back({{"name", name}, {"set", set}, {"epochs", c.paper_cp1.epochs},
                        {"coverage", coverage}, {"bound_over_error", over}});
        table << "| " << name << " | " << set << " | " << c.paper_cp1.epochs << " | " << share(c.paper_cp1) << " -> "
              << share(c.paper_fitted) << " | " << share(c.run_radius) << " | "
              << (graph ? share(c.scaled_graph) : "-") << " | " << share(c.drift) << " |\n";
    }
    // Pooled over the runs of each GROUP (a scenario, say), in order of first appearance.
    void addGroups(const std::vector<uncertainty::CalibrationRun>& runs,
                   const std::vector<uncertainty::CoverageTally>& tallies, const char* set) {
        std::vector<std::string> names;
        for (const auto& j : runs)
            if (!j.group.empty() && std::find(names.begin(), names.end(), j.group) == names.end())
                names.push_back(j.group);
        for (const auto& g : names) {
            uncertainty::CoverageTally t;
            for (std::size_t r = 0; r < runs.size(); ++r)
                if (runs[r].group == g) t += tallies[r];
            add("group " + g, set, t);
        }
    }
};

// Each run counted once; the pooled and per-GROUP rows add up its tallies.
void coverageRows(const std::vector<uncertainty::CalibrationRun>& train,
                  const std::vector<uncertainty::CalibrationRun>& test, const uncertainty::FittedModel& m,
                  CoverageRows& out) {
    out.has_scale = m.graph_scale > 0.0;
    out.table << "| run | set | epochs | C_p sqrt(U) coverage: C_p=1 -> fitted | run's radius95 coverage | "
                 "scaled graph radius coverage | drift radius coverage |\n|---|---|---:|---:|---:|---:|---:|\n";
    std::vector<uncertainty::CoverageTally> fit, held;
    for (const auto& j : train) fit.push_back(uncertainty::tallyCoverage(j, m));
    for (const auto& j : test) held.push_back(uncertainty::tallyCoverage(j, m));
    auto pooled = [](const std::vector<uncertainty::CoverageTally>& tallies) {
        uncertainty::CoverageTally t;
        for (const auto& c : tallies) t += c;
        return t;
    };
    for (std::size_t r = 0; r < train.size(); ++r) out.add(train[r].name, "fit", fit[r]);
    for (std::size_t r = 0; r < test.size(); ++r) out.add(test[r].name, "held out", held[r]);
    if (train.size() > 1) out.add("all fitted runs", "fit, pooled", pooled(fit));
    if (test.size() > 1) out.add("all held-out runs", "held out, pooled", pooled(held));
    out.addGroups(train, fit, "fit, pooled");
    out.addGroups(test, held, "held out, pooled");
}

// The fitted keys as `run --config` reads them, with the paper's refit as comments.
std::string modelYaml(const uncertainty::FittedModel& m, const CalibrateOptions& o, std::size_t runs) {
    const uncertainty::PaperFit& pf = m.paper;
    std::ostringstream y;
    y << "# ndtslam calibrate: fitted so that the radius covers the 3D error in " << o.target * 100
      << " % of the training epochs\n# (" << m.epochs << " epochs from " << runs
      << " runs). Use with `ndtslam run --config`.\n"
      << std::setprecision(6) << "odometry:\n  paper:\n    C_p: " << m.cp << "\n"
      << "# The paper's model refitted whole, for comparison (not applied: C_t and C_N change U, and\n"
      << "# C_r, like C_p, weighs the graph's edges): C_t " << pf.c_t << " and C_N " << pf.c_n << " (" << pf.f_t
      << " and " << pf.f_n << " x the runs'; the sharpest C_p sqrt(U)\n# at the target), then C_p " << pf.cp
      << "; C_r " << pf.c_r << " (rad per sqrt(U) and axis, from " << pf.rot_epochs << " steps' rotation errors).\n";
    if (m.graph_scale > 0.0)
        y << "radius95_scale: " << m.graph_scale << "\n";
    else
        y << "# radius95_scale: not fitted (the runs carry the drift model's radius, not the graph's)\n";
    y << "# The drift model (radius95_m = radius95_floor_m + radius95_per_m x distance travelled\n"
      << "# x exp(radius95_moving_gain x mean moving vehicles per scan)); radius95_per_m 0 keeps the\n"
      << "# graph's scaled radius.\n"
      << "radius95_per_m: " << (o.model == "drift" ? m.per_m : 0.0) << "\nradius95_floor_m: " << o.floor << "\n"
      << "radius95_moving_gain: " << (o.model == "drift" ? m.gain : 0.0) << "\n";
    return y.str();
}

std::string calibrateJson(const uncertainty::FittedModel& m, const CalibrateOptions& o, std::size_t train,
                          std::size_t test, const ojson& rows) {
    const uncertainty::PaperFit& pf = m.paper;
    const ojson paper = {{"C_p", pf.cp},        {"C_t", pf.c_t},
                         {"C_N", pf.c_n},       {"C_t_factor", pf.f_t},
                         {"C_N_factor", pf.f_n}, {"C_r", std::isfinite(pf.c_r) ? ojson(pf.c_r) : ojson(nullptr)},
                         {"rotation_epochs", pf.rot_epochs}};
    const ojson model = {{"C_p", m.cp},
                         {"radius95_scale", m.graph_scale > 0.0 ? ojson(m.graph_scale) : ojson(nullptr)},
                         {"radius95_per_m", o.model == "drift" ? m.per_m : 0.0},
                         {"radius95_floor_m", o.floor},
                         {"radius95_moving_gain", o.model == "drift" ? m.gain : 0.0}};
    return ojson{{"target", o.target}, {"fit_epochs", m.epochs}, {"fit_runs", train}, {"held_out_runs", test},
                 {"model", model},     {"paper_refit", paper},   {"rows", rows}}
               .dump(2) +
           "\n";
}

// One writeFilesAtomically (all or nothing) when both files share a folder; else the JSON
// first, so that a failure leaves no model without its table.
void writeCalibration(const CalibrateOptions& o, const std::string& yaml, const std::string& json_text) {
    auto folder = [](const std::string& f) {
        const std::filesystem::path p(f);
        return p.has_parent_path() ? p.parent_path().string() : std::string(".");
    };
    auto leaf = [](const std::string& f) { return std::filesystem::path(f).filename().string(); };
    std::vector<std::pair<std::string, std::string>> files = {{leaf(o.out), yaml}};
    if (!o.json.empty()) {
        if (folder(o.json) == folder(o.out))
            files.push_back({leaf(o.json), json_text});
        else
            io::writeFileAtomically(o.json, json_text);
    }
    io::writeFilesAtomically(folder(o.out), files);
}

int runCalibrate(const CalibrateOptions& o) {
    checkOptions(o);
    const std::optional<double> gain = parseGain(o.gain);
    std::vector<uncertainty::CalibrationRun> train, test;
    for (const auto& p : o.pairs) train.push_back(join(p));
    for (const auto& p : o.holdout) test.push_back(join(p));
    const uncertainty::FittedModel model = uncertainty::fitModel(train, o.target, o.floor, gain);
    if (o.model == "graph" && !(model.graph_scale > 0.0))
        throw Error("--model", "graph needs runs with the graph's radius (radius95_per_m 0); these carry the drift model's");
    CoverageRows rows;
    coverageRows(train, test, model, rows);
    const std::string yaml = modelYaml(model, o, train.size());
    writeCalibration(o, yaml, o.json.empty() ? "" : calibrateJson(model, o, train.size(), test.size(), rows.rows));
    if (!o.quiet) std::cout << yaml << "\n" << rows.table.str();
    return 0;
}

}  // namespace

Action addCalibrateCommand(CLI::App& app) {
    auto o = std::make_shared<CalibrateOptions>();
    CLI::App* sub = app.add_subcommand("calibrate", "Fit C_p and the 95 % radius scale against ground truth");
    sub->add_option("--pair", o->pairs, "RUN_DIR,EVAL_DIR[,GROUP] of a run and its `eval` (repeatable): fitted on; runs of "
                    "one GROUP (a scenario) also get a pooled row");
    sub->add_option("--holdout", o->holdout, "RUN_DIR,EVAL_DIR[,GROUP] (repeatable): only checked");
    sub->add_flag("--quiet", o->quiet, "no model and table on stdout (the files have them)");
    sub->add_option("--target", o->target, "coverage to fit (default 0.95)");
    sub->add_option("--floor", o->floor, "m: the drift model's radius at zero distance (default 0, as default mode's)");
    sub->add_option("--model", o->model,
                    "drift | graph: the 95 % radius the written model selects (default drift: "
                    "floor + per metre travelled; graph: the pose graph's, scaled)");
    sub->add_option("--gain", o->gain,
                    "the drift model's traffic gain: fit (default: alike needs across GROUPs, or runs) or a "
                    "number (0: distance only)");
    sub->add_option("--out", o->out,
                    "model.yaml (C_p, radius95_scale, radius95_per_m, radius95_floor_m, radius95_moving_gain)");
    sub->add_option("--json", o->json,
                    "also write the table as JSON: the model, and per run, pooled set and GROUP each bound's "
                    "coverage and its mean over the error's mean");
    return [o] { return runCalibrate(*o); };
}

}  // namespace ndtslam::app
