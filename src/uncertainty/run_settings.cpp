// What calibrate takes from a run's run.json: the settings its radii were made with.
#include <nlohmann/json.hpp>

#include "ndtslam/core/error.hpp"
#include "ndtslam/uncertainty/calibration.hpp"

namespace ndtslam::uncertainty {

namespace {

using json = nlohmann::json;

// j[key] as a number, `fallback` when it is missing; Error naming the key for another type.
double numberOr(const json& j, const char* key, double fallback, const std::string& path) {
    if (!j.is_object() || !j.contains(key)) return fallback;
    if (!j.at(key).is_number()) throw Error(path, std::string("'") + key + "' is not a number");
    return j.at(key).get<double>();
}

const json& objectOr(const json& j, const char* key, const json& empty) {
    return j.is_object() && j.contains(key) && j.at(key).is_object() ? j.at(key) : empty;
}

}  // namespace

void applyRunSettings(const std::string& run_json, const std::string& path, CalibrationRun& run) {
    const json j = json::parse(run_json, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw Error(path, "is not valid JSON (an object)");
    static const json empty = json::object();
    const json& config = objectOr(j, "config", empty);
    // Runs written before the nested layout had the paper's constants at the top level.
    const json& paper = config.contains("odometry") ? objectOr(objectOr(config, "odometry", empty), "paper", empty)
                                                    : config;
    run.run_ct = numberOr(paper, "C_t", 1.0, path);
    run.run_cn = numberOr(paper, "C_N", 0.01, path);
    // The radius95_scale the run applied, so that the fitted scale is one `run --config` takes as
    // it is; 0 for a drift-model radius, which has no graph radius to scale.
    if (numberOr(config, "radius95_per_m", 0.0, path) > 0.0) {
        run.run_scale = 0.0;
        return;
    }
    run.run_scale = numberOr(config, "radius95_scale", 1.0, path);
    if (!(run.run_scale > 0.0)) throw Error(path, "radius95_scale must be positive");
}

}  // namespace ndtslam::uncertainty
