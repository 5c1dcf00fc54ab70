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
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/uncertainty/calibration.hpp"
#include "ndtslam/io/reliability_csv.hpp"

namespace ndtslam::app {

namespace {

// Named columns of a CSV with a header line; `optional` ones may be missing (left out).
std::map<std::string, std::vector<double>> readColumns(const std::string& path, const std::vector<std::string>& names,
                                                       const std::vector<std::string>& optional = {}) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open");
    std::string line;
    if (!std::getline(f, line)) throw Error(path, "is empty");
    const std::vector<std::string> header = io::splitCsvLine(line);
    std::vector<int> idx;
    std::vector<std::string> cols;
    for (const auto& n : names) {
        const auto it = std::find(header.begin(), header.end(), n);
        if (it == header.end()) throw Error(path, "has no column '" + n + "'");
        idx.push_back(int(it - header.begin()));
        cols.push_back(n);
    }
    for (const auto& n : optional) {
        const auto it = std::find(header.begin(), header.end(), n);
        if (it != header.end()) idx.push_back(int(it - header.begin())), cols.push_back(n);
    }
    std::map<std::string, std::vector<double>> out;
    std::size_t row = 1;
    while (std::getline(f, line)) {
        ++row;
        if (line.empty()) continue;
        const std::vector<std::string> v = io::splitCsvLine(line);
        for (std::size_t k = 0; k < cols.size(); ++k) {
            if (std::size_t(idx[k]) >= v.size()) throw Error(path, "line " + std::to_string(row) + " is short");
            char* end = nullptr;
            const double x = std::strtod(v[std::size_t(idx[k])].c_str(), &end);
            if (end == v[std::size_t(idx[k])].c_str()) throw Error(path, "line " + std::to_string(row) + ": not a number");
            out[cols[k]].push_back(x);
        }
    }
    return out;
}

// The run's configuration from its run.json (an empty object without one).
nlohmann::json runConfig(const std::string& run) {
    const std::string path = run + "/run.json";
    std::ifstream f(path);
    if (!f) return nlohmann::json::object();
    nlohmann::json j;
    try {
        f >> j;
    } catch (const std::exception&) {
        throw Error(path, "is not valid JSON");
    }
    return j.value("config", nlohmann::json::object());
}

// The run's own radius95_scale, so that the fitted scale is one `run --config` can take as it
// is (the run's radius95_m is the graph's radius times it); 0 for a drift-model radius.
double runRadiusScale(const nlohmann::json& c, const std::string& run) {
    if (c.value("radius95_per_m", 0.0) > 0.0) return 0.0;
    const double s = c.value("radius95_scale", 1.0);
    if (!(s > 0.0)) throw Error(run + "/run.json", "radius95_scale must be positive");
    return s;
}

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
    auto err = readColumns(ev + "/errors.csv", {"t", "error_3d_m"}, {"rpe_rot_deg"});
    uncertainty::CalibrationRun j;
    j.name = run;
    const nlohmann::json cfg = runConfig(run);
    j.run_scale = runRadiusScale(cfg, run);
    j.run_ct = cfg.value("C_t", 1.0);
    j.run_cn = cfg.value("C_N", 0.01);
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

int runCalibrate(const CalibrateOptions& o) {
    if (o.pairs.empty()) throw Error("--pair", "at least one RUN_DIR,EVAL_DIR is required");
    if (o.out.empty()) throw Error("--out", "is required");
    if (!o.json.empty() && std::filesystem::path(o.json).lexically_normal() == std::filesystem::path(o.out).lexically_normal())
        throw Error("--json", "must differ from --out");
    if (!(o.target > 0.0 && o.target < 1.0)) throw Error("--target", "must be a share in (0, 1)");
    if (!(o.floor >= 0.0)) throw Error("--floor", "must be >= 0 metres");
    if (o.model != "drift" && o.model != "graph") throw Error("--model", "expected drift or graph, got '" + o.model + "'");
    double fixed_gain = 0.0;
    if (o.gain != "fit") {
        char* end = nullptr;
        fixed_gain = std::strtod(o.gain.c_str(), &end);
        if (o.gain.empty() || *end != '\0' || !(std::abs(fixed_gain) <= 5.0))
            throw Error("--gain", "expected fit or a number in [-5, 5], got '" + o.gain + "'");
    }
    std::vector<uncertainty::CalibrationRun> train, test;
    for (const auto& p : o.pairs) train.push_back(join(p));
    for (const auto& p : o.holdout) test.push_back(join(p));
    // The coefficient each epoch would need for its radius to just cover its error; the
    // target quantile of those over all training epochs is the fit. The graph radius's scale
    // only from runs that have one (not the drift model's).
    std::vector<double> need_cp, need_scale, need_per_m;
    for (const uncertainty::CalibrationRun& j : train)
        for (std::size_t i = 0; i < j.err.size(); ++i) {
            need_cp.push_back(j.err[i] / j.sqrt_u[i]);
            if (j.run_scale > 0.0 && j.r95[i] > 0.0) need_scale.push_back(j.err[i] / (j.r95[i] / j.run_scale));
        }
    const double gain = o.gain == "fit" ? uncertainty::fitTrafficGain(train, o.floor, o.target) : fixed_gain;
    for (const uncertainty::CalibrationRun& j : train) uncertainty::driftNeeds(j, o.floor, gain, need_per_m);
    const bool has_scale = !need_scale.empty();
    if (o.model == "graph" && !has_scale)
        throw Error("--model", "graph needs runs with the graph's radius (radius95_per_m 0); these carry the drift model's");
    const double cp = uncertainty::quantile(need_cp, o.target), scale = has_scale ? uncertainty::quantile(need_scale, o.target) : 1.0;
    const double per_m = need_per_m.empty() ? 0.0 : uncertainty::quantile(need_per_m, o.target);
    const uncertainty::PaperFit pf = uncertainty::fitPaper(train, o.target);
    std::ostringstream yaml, table;
    table << std::fixed << std::setprecision(3);
    table << "| run | set | epochs | C_p sqrt(U) coverage: C_p=1 -> fitted | run's radius95 coverage | scaled graph radius "
             "coverage | drift radius coverage |\n|---|---|---:|---:|---:|---:|---:|\n";
    // Each coverage over the epochs where its radius is given (n_r: the run's radius > 0, also
    // the scaled graph radius's where the runs have the graph's; n_d: the drift radius > 0).
    // The sums give each bound's mean over the error's mean on the same epochs (above 1 it
    // over-estimates): e over n, e_r over n_r, e_d over n_d.
    struct Count {
        std::size_t n = 0, c1 = 0, c2 = 0, n_r = 0, r1 = 0, r2 = 0, n_d = 0, d = 0;
        std::size_t c3 = 0;  // C_p sqrt(U) with C_p, C_t and C_N refitted
        double e = 0, u = 0, u3 = 0, e_r = 0, r = 0, g = 0, e_d = 0, b_d = 0;
        bool graph = true;  // every run has the graph's radius
        Count& operator+=(const Count& o) {
            n += o.n, c1 += o.c1, c2 += o.c2, c3 += o.c3, n_r += o.n_r, r1 += o.r1, r2 += o.r2, n_d += o.n_d, d += o.d;
            e += o.e, u += o.u, u3 += o.u3, e_r += o.e_r, r += o.r, g += o.g, e_d += o.e_d, b_d += o.b_d;
            graph = graph && o.graph;
            return *this;
        }
    };
    auto count = [&](const uncertainty::CalibrationRun& j) {
        Count c;
        c.graph = j.run_scale > 0.0;
        for (std::size_t i = 0; i < j.err.size(); ++i) {
            const double e = j.err[i];
            ++c.n, c.e += e, c.u += j.sqrt_u[i];
            c.c1 += j.sqrt_u[i] >= e, c.c2 += cp * j.sqrt_u[i] >= e;
            const double b3 = pf.cp * uncertainty::paperRootU(j, i, pf.f_t, pf.f_n);
            c.c3 += b3 >= e, c.u3 += b3;
            if (j.r95[i] > 0.0) {
                ++c.n_r, c.r1 += j.r95[i] >= e, c.e_r += e, c.r += j.r95[i];
                if (c.graph) {
                    const double graph = scale * j.r95[i] / j.run_scale;
                    c.r2 += graph >= e, c.g += graph;
                }
            }
            const double drift = o.floor + per_m * j.dist[i] * std::exp(gain * j.moving[i]);
            if (drift > 0.0) ++c.n_d, c.d += drift >= e, c.e_d += e, c.b_d += drift;
        }
        return c;
    };
    auto share = [](std::size_t k, std::size_t n) {
        std::ostringstream s;
        s << std::fixed << std::setprecision(3);
        if (n)
            s << double(k) / double(n);
        else
            s << "-";
        return s.str();
    };
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    auto row = [&](const std::string& name, const char* set, const Count& c) {
        auto frac = [](std::size_t k, std::size_t n) { return n ? nlohmann::ordered_json(double(k) / double(n)) : nullptr; };
        auto ratio = [](double b, double e) { return e > 0.0 ? nlohmann::ordered_json(b / e) : nullptr; };
        const bool graph = c.graph && has_scale;
        rows.push_back({{"name", name},
                        {"set", set},
                        {"epochs", c.n},
                        {"coverage",
                         {{"cp_sqrt_u_1", frac(c.c1, c.n)},
                          {"cp_sqrt_u_fitted", frac(c.c2, c.n)},
                          {"cp_sqrt_u_refit", frac(c.c3, c.n)},
                          {"run_radius95", frac(c.r1, c.n_r)},
                          {"scaled_graph", graph ? frac(c.r2, c.n_r) : nullptr},
                          {"drift", frac(c.d, c.n_d)}}},
                        {"bound_over_error",
                         {{"cp_sqrt_u_1", ratio(c.u, c.e)},
                          {"cp_sqrt_u_fitted", ratio(cp * c.u, c.e)},
                          {"cp_sqrt_u_refit", ratio(c.u3, c.e)},
                          {"run_radius95", ratio(c.r, c.e_r)},
                          {"scaled_graph", graph ? ratio(c.g, c.e_r) : nullptr},
                          {"drift", ratio(c.b_d, c.e_d)}}}});
        table << "| " << name << " | " << set << " | " << c.n << " | " << share(c.c1, c.n) << " -> " << share(c.c2, c.n)
              << " | " << share(c.r1, c.n_r) << " | " << (c.graph && has_scale ? share(c.r2, c.n_r) : "-") << " | "
              << share(c.d, c.n_d) << " |\n";
    };
    // Each run counted once; the pooled and per-GROUP rows add up its counts.
    std::vector<Count> train_counts, test_counts;
    for (const auto& j : train) train_counts.push_back(count(j));
    for (const auto& j : test) test_counts.push_back(count(j));
    auto pooled = [](const std::vector<Count>& counts) {
        Count t;
        for (const Count& c : counts) t += c;
        return t;
    };
    for (std::size_t r = 0; r < train.size(); ++r) row(train[r].name, "fit", train_counts[r]);
    for (std::size_t r = 0; r < test.size(); ++r) row(test[r].name, "held out", test_counts[r]);
    if (train.size() > 1) row("all fitted runs", "fit, pooled", pooled(train_counts));
    if (test.size() > 1) row("all held-out runs", "held out, pooled", pooled(test_counts));
    // Per GROUP (a scenario, say), pooled over its runs: fitted and held out apart.
    auto groups = [&](const std::vector<uncertainty::CalibrationRun>& runs, const std::vector<Count>& counts, const char* set) {
        std::vector<std::string> names;
        for (const auto& j : runs)
            if (!j.group.empty() && std::find(names.begin(), names.end(), j.group) == names.end()) names.push_back(j.group);
        for (const auto& g : names) {
            Count t;
            for (std::size_t r = 0; r < runs.size(); ++r)
                if (runs[r].group == g) t += counts[r];
            row("group " + g, set, t);
        }
    };
    groups(train, train_counts, "fit, pooled");
    groups(test, test_counts, "held out, pooled");
    yaml << "# ndtslam calibrate: fitted so that the radius covers the 3D error in " << o.target * 100
         << " % of the training epochs\n# (" << need_cp.size() << " epochs from " << train.size()
         << " runs). Use with `ndtslam run --config`.\n"
         << std::setprecision(6) << "odometry:\n  paper:\n    C_p: " << cp << "\n"
         << "# The paper's model refitted whole, for comparison (not applied: C_t and C_N change U, and\n"
         << "# C_r, like C_p, weighs the graph's edges): C_t " << pf.c_t << " and C_N " << pf.c_n << " (" << pf.f_t << " and " << pf.f_n << " x the runs'; the sharpest C_p sqrt(U)\n"
         << "# at the target), then C_p " << pf.cp << "; C_r " << pf.c_r << " (rad per sqrt(U) and axis, from "
         << pf.rot_epochs << " steps' rotation errors).\n";
    if (has_scale)
        yaml << "radius95_scale: " << scale << "\n";
    else
        yaml << "# radius95_scale: not fitted (the runs carry the drift model's radius, not the graph's)\n";
    yaml << "# The drift model (radius95_m = radius95_floor_m + radius95_per_m x distance travelled\n"
         << "# x exp(radius95_moving_gain x mean moving vehicles per scan)); radius95_per_m 0 keeps the\n"
         << "# graph's scaled radius.\n"
         << "radius95_per_m: " << (o.model == "drift" ? per_m : 0.0) << "\nradius95_floor_m: " << o.floor << "\n"
         << "radius95_moving_gain: " << (o.model == "drift" ? gain : 0.0) << "\n";
    auto folder = [](const std::string& f) {
        const std::filesystem::path p(f);
        return p.has_parent_path() ? p.parent_path().string() : std::string(".");
    };
    auto leaf = [](const std::string& f) { return std::filesystem::path(f).filename().string(); };
    std::string json_text;
    if (!o.json.empty()) {
        auto finite = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
        const nlohmann::ordered_json paper = {{"C_p", pf.cp},
                                              {"C_t", pf.c_t},
                                              {"C_N", pf.c_n},
                                              {"C_t_factor", pf.f_t},
                                              {"C_N_factor", pf.f_n},
                                              {"C_r", finite(pf.c_r)},
                                              {"rotation_epochs", pf.rot_epochs}};
        const nlohmann::ordered_json model = {{"C_p", cp},
                                              {"radius95_scale", has_scale ? nlohmann::ordered_json(scale) : nullptr},
                                              {"radius95_per_m", o.model == "drift" ? per_m : 0.0},
                                              {"radius95_floor_m", o.floor},
                                              {"radius95_moving_gain", o.model == "drift" ? gain : 0.0}};
        const nlohmann::ordered_json j = {{"target", o.target}, {"fit_epochs", need_cp.size()}, {"fit_runs", train.size()},
                                          {"held_out_runs", test.size()}, {"model", model}, {"paper_refit", paper}, {"rows", rows}};
        json_text = j.dump(2) + "\n";
    }
    // One writeAll (all or nothing) when both files share a folder; else the JSON first, so
    // that a failure leaves no model without its table.
    std::vector<std::pair<std::string, std::string>> files = {{leaf(o.out), yaml.str()}};
    if (!o.json.empty()) {
        if (folder(o.json) == folder(o.out))
            files.push_back({leaf(o.json), json_text});
        else
            io::writeFilesAtomically(folder(o.json), {{leaf(o.json), json_text}});
    }
    io::writeFilesAtomically(folder(o.out), files);
    if (!o.quiet) std::cout << yaml.str() << "\n" << table.str();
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
