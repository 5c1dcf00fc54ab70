// The numbers of eval's summary.json and its compare table, shared by `ndtslam eval` and the Python module.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iomanip>
#include <iterator>
#include <optional>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/eval/metrics.hpp"

namespace ndtslam::eval {

namespace {

using ojson = nlohmann::ordered_json;

ojson statsJson(const Stats& s) { return {{"mean", s.mean}, {"std", s.std}, {"rmse", s.rmse}, {"max", s.max}}; }

ojson optionalJson(const std::optional<double>& v) { return v ? ojson(*v) : ojson(nullptr); }

}  // namespace

std::string metricsJson(const EvalResult& r) {
    ojson j;
    for (const auto& [key, stats] : {std::pair{"lateral", &r.lateral}, {"longitudinal", &r.longitudinal},
                                     {"altitude", &r.altitude}, {"horizontal", &r.horizontal},
                                     {"error_3d", &r.error_3d}, {"paper_2d", &r.paper_2d}, {"paper_3d", &r.paper_3d}})
        j[key] = statsJson(*stats);
    j["gradient_2d"] = r.gradient_2d;
    j["gradient_3d"] = r.gradient_3d;
    j["paper_gradient_2d"] = r.paper_gradient_2d;
    j["paper_gradient_3d"] = r.paper_gradient_3d;
    // The gradients' std as the paper's tables give it: the error's std over the duration.
    if (r.duration_s > 0.0) {
        j["gradient_2d_std"] = r.horizontal.std / r.duration_s;
        j["gradient_3d_std"] = r.error_3d.std / r.duration_s;
        j["paper_gradient_2d_std"] = r.paper_2d.std / r.duration_s;
        j["paper_gradient_3d_std"] = r.paper_3d.std / r.duration_s;
    }
    j["ate_rmse_m"] = r.ate_rmse_m;
    j["rpe_trans_rmse_m"] = r.rpe_trans_rmse_m;
    j["rpe_rot_rmse_deg"] = r.rpe_rot_rmse_deg;
    j["kitti_t_err_pct"] = optionalJson(r.kitti_t_err_pct);
    j["kitti_r_err_deg_per_100m"] = optionalJson(r.kitti_r_err_deg_per_100m);
    return j.dump();
}

BoundStats boundStats(const std::vector<EpochError>& epochs, const std::vector<double>& times,
                      const std::vector<double>& paper_bound, const std::vector<double>& radius95,
                      double max_dt) {
    BoundStats b;
    if (times.empty()) return b;
    b.paper_bound = reliabilityStats(epochs, times, paper_bound, max_dt);
    // Epochs without a radius (the first, the gauge) are left out in reliabilityStats.
    if (std::any_of(radius95.begin(), radius95.end(), [](double x) { return x > 0.0; }))
        b.radius95 = reliabilityStats(epochs, times, radius95, max_dt);
    return b;
}

std::string reliabilityJson(const BoundStats& bounds) {
    const std::optional<ReliabilityStats>&rel = bounds.paper_bound, &rel95 = bounds.radius95;
    ojson j;
    j["reliability"] = rel ? statsJson(rel->radius) : ojson(nullptr);
    j["coverage"] = rel ? ojson(rel->coverage) : ojson(nullptr);
    if (rel) {
        j["reliability_epochs"] = rel->epochs;
        j["reliability_mean_over_m"] = rel->mean_over_m;
        j["reliability_mean_under_m"] = rel->mean_under_m;
    }
    j["radius95"] = rel95 ? statsJson(rel95->radius) : ojson(nullptr);
    j["coverage_95"] = rel95 ? ojson(rel95->coverage) : ojson(nullptr);
    if (rel95) {
        j["radius95_mean_over_m"] = rel95->mean_over_m;
        j["radius95_mean_under_m"] = rel95->mean_under_m;
    }
    return j.dump();
}

namespace {

// j[key] (or j[key][field]) when it is a number.
std::optional<double> numberAt(const ojson& j, const char* key, const char* field = nullptr) {
    if (!j.contains(key)) return std::nullopt;
    const ojson* v = &j.at(key);
    if (field) v = v->is_object() && v->contains(field) ? &v->at(field) : nullptr;
    if (!v || !v->is_number()) return std::nullopt;
    return v->get<double>();
}

std::string cell(const std::optional<double>& v, int precision) {
    if (!v) return "n/a";
    std::ostringstream s;
    s << std::fixed << std::setprecision(precision) << *v;
    return s.str();
}

}  // namespace

std::string compareTable(const std::vector<std::pair<std::string, std::string>>& summaries) {
    struct Column {
        const char *title, *key, *field;
    };
    static const Column columns[] = {
        {"lateral", "lateral", "mean"},     {"longitudinal", "longitudinal", "mean"}, {"altitude", "altitude", "mean"},
        {"2D paper", "paper_2d", "mean"},   {"2D eucl.", "horizontal", "mean"},       {"3D paper", "paper_3d", "mean"},
        {"3D eucl.", "error_3d", "mean"},   {"reliability", "reliability", "mean"},   {"coverage", "coverage", nullptr},
        {"ATE RMSE", "ate_rmse_m", nullptr}};
    std::ostringstream out;
    out << "| run | epochs |";
    for (const Column& c : columns) out << ' ' << c.title << " |";
    out << "\n|---|---:|";
    for (std::size_t i = 0; i < std::size(columns); ++i) out << "---:|";
    out << '\n';
    for (const auto& [folder, text] : summaries) {
        const ojson j = ojson::parse(text, nullptr, false);
        if (j.is_discarded() || !j.is_object()) throw Error(folder + "/summary.json", "not an eval summary (a JSON object)");
        out << "| " << folder << " | " << cell(numberAt(j, "epochs"), 0) << " |";
        for (const Column& c : columns) out << ' ' << cell(numberAt(j, c.key, c.field), 3) << " |";
        out << '\n';
    }
    return out.str();
}

}  // namespace ndtslam::eval
