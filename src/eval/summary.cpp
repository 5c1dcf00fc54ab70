// The numbers of eval's summary.json, shared by `ndtslam eval` and the Python module.
#include <nlohmann/json.hpp>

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

}  // namespace ndtslam::eval
