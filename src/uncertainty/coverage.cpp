// The fits of `calibrate` and how each bound covers the error on a run.
#include <cmath>

#include "ndtslam/uncertainty/calibration.hpp"

namespace ndtslam::uncertainty {

double FittedModel::drift(const CalibrationRun& run, std::size_t i) const {
    return floor + per_m * run.dist[i] * std::exp(gain * run.moving[i]);
}

FittedModel fitModel(const std::vector<CalibrationRun>& train, double target, double floor,
                     std::optional<double> gain) {
    // The coefficient each epoch would need for its radius to just cover its error; the target
    // quantile of those over all training epochs is the fit. The graph radius's scale only
    // from runs that have one (not the drift model's).
    std::vector<double> need_cp, need_scale, need_per_m;
    for (const CalibrationRun& j : train)
        for (std::size_t i = 0; i < j.err.size(); ++i) {
            need_cp.push_back(j.err[i] / j.sqrt_u[i]);
            if (j.run_scale > 0.0 && j.r95[i] > 0.0)
                need_scale.push_back(j.err[i] / (j.r95[i] / j.run_scale));
        }
    FittedModel m;
    m.target = target;
    m.floor = floor;
    m.epochs = need_cp.size();
    m.gain = gain ? *gain : fitTrafficGain(train, floor, target);
    for (const CalibrationRun& j : train) driftNeeds(j, floor, m.gain, need_per_m);
    if (!need_cp.empty()) m.cp = quantile(need_cp, target);
    if (!need_scale.empty()) m.graph_scale = quantile(need_scale, target);
    if (!need_per_m.empty()) m.per_m = quantile(need_per_m, target);
    m.paper = fitPaper(train, target);
    return m;
}

void BoundTally::add(double bound, double error) {
    ++epochs;
    covered += bound >= error ? 1 : 0;
    bound_sum += bound;
    error_sum += error;
}

BoundTally& BoundTally::operator+=(const BoundTally& o) {
    epochs += o.epochs;
    covered += o.covered;
    bound_sum += o.bound_sum;
    error_sum += o.error_sum;
    return *this;
}

std::optional<double> BoundTally::coverage() const {
    if (epochs == 0) return std::nullopt;
    return double(covered) / double(epochs);
}

std::optional<double> BoundTally::boundOverError() const {
    if (!(error_sum > 0.0)) return std::nullopt;
    return bound_sum / error_sum;
}

CoverageTally& CoverageTally::operator+=(const CoverageTally& o) {
    paper_cp1 += o.paper_cp1;
    paper_fitted += o.paper_fitted;
    paper_refit += o.paper_refit;
    run_radius += o.run_radius;
    scaled_graph += o.scaled_graph;
    drift += o.drift;
    graph = graph && o.graph;
    return *this;
}

CoverageTally tallyCoverage(const CalibrationRun& j, const FittedModel& m) {
    CoverageTally c;
    c.graph = j.run_scale > 0.0;
    for (std::size_t i = 0; i < j.err.size(); ++i) {
        const double e = j.err[i];
        c.paper_cp1.add(j.sqrt_u[i], e);
        c.paper_fitted.add(m.cp * j.sqrt_u[i], e);
        c.paper_refit.add(m.paper.cp * paperRootU(j, i, m.paper.f_t, m.paper.f_n), e);
        if (j.r95[i] > 0.0) {
            c.run_radius.add(j.r95[i], e);
            if (c.graph) c.scaled_graph.add(m.graph_scale * j.r95[i] / j.run_scale, e);
        }
        const double drift = m.drift(j, i);
        if (drift > 0.0) c.drift.add(drift, e);
    }
    return c;
}

}  // namespace ndtslam::uncertainty
