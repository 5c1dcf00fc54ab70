// The numbers of eval's summary.json, shared by `ndtslam eval` and the Python module.
#include <nlohmann/json.hpp>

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
