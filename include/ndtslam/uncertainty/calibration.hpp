#pragma once
// Fitting the uncertainty models against ground truth (`ndtslam calibrate`): the paper's C_p,
// C_t, C_N and C_r (eq 5-10) and the drift model of the 95 % radius with its traffic term.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ndtslam/core/statistics.hpp"

namespace ndtslam::uncertainty {

// One run joined with its evaluation at its common epochs: error, sqrt(U), radius95, distance
// travelled and mean moving vehicles per scan so far (0 for runs written before that column).
struct CalibrationRun {
    std::string name, group;
    std::vector<double> err, sqrt_u, r95, dist, moving;
    // eq 5-6's terms of U as the run computed them, and the rotation error of the step from the
    // previous epoch (rad; NaN for evaluations written before that column).
    std::vector<double> u_t, u_n, rot;
    double run_ct = 1.0, run_cn = 0.01;  // the run's C_t and C_N (run.json), the paper's defaults
    // The radius95_scale the run applied (run.json), 1 without one; 0 when the run's radius95_m
    // is the drift model's: it has no graph radius to scale.
    double run_scale = 1.0;
};

// Sets run_ct, run_cn and run_scale from a run's run.json text (`path` names it in errors):
// the paper's defaults for keys it lacks. Throws Error for text that is not a JSON object, a
// value that is not a number, or a radius95_scale that is not positive.
void applyRunSettings(const std::string& run_json, const std::string& path, CalibrationRun& run);

// The q-quantile of v (linear between order statistics); v must not be empty.
using ndtslam::quantile;

// What each epoch of the drift model needs per metre for its radius to just cover its error,
// with the traffic factor exp(gain x mean moving vehicles) divided out (an epoch within the
// floor needs nothing), appended to `out`; none at zero distance.
void driftNeeds(const CalibrationRun& run, double floor, double gain, std::vector<double>& out);

// The traffic gain that makes the needed per-metre rate most alike across groups (scenarios;
// each run its own group without one): least variance of the log of each group's target
// quantile, over gains in [-1, 1] in steps of 0.005. 0 with fewer than two groups or no
// traffic in the runs.
double fitTrafficGain(const std::vector<CalibrationRun>& runs, double floor, double target);

// sqrt of eq 7's U with C_t and C_N times the run's by the factors f_t and f_n (U as the run
// wrote it at 1 and 1), kept above 1e-6 where a factor 0 leaves nothing.
double paperRootU(const CalibrationRun& run, std::size_t i, double f_t, double f_n);

// The paper's coefficients refitted: C_t and C_N (eq 5-6) as factors of each run's own, the
// pair (from 0, 1/64 .. 1024 in factors of 2) whose C_p sqrt(U), with C_p fitted at the
// target, has the least mean over the training epochs (the sharpest bound at the same
// coverage); then C_p. C_r (eq 10, the rotation's standard deviation per axis, C_r sqrt(U)):
// the target quantile of each step's rotation error over sqrt(U), divided by the square root
// of the chi-square quantile with 3 degrees of freedom.
struct PaperFit {
    double f_t = 1.0, f_n = 1.0;  // the factors
    double c_t = 0.0, c_n = 0.0;  // C_t and C_N (the factors times the first run's)
    double cp = 0.0, c_r = 0.0;   // c_r NaN without rotation errors
    std::size_t rot_epochs = 0;
};
PaperFit fitPaper(const std::vector<CalibrationRun>& runs, double target);

// The p-quantile of the chi-square distribution with 3 degrees of freedom.
double chi2Quantile3(double p);

// Everything `calibrate` fits on its training runs, each at the target coverage: the paper's
// C_p (C_p sqrt(U) just covering the error in that share of epochs), the scale of the graph's
// radius (from runs that carry it; 0 when none does), the drift model's rate per metre with
// its floor and traffic gain, and the paper's model refitted whole.
struct FittedModel {
    double target = 0.95;
    double cp = 1.0, graph_scale = 0.0;
    double floor = 0.0, gain = 0.0, per_m = 0.0;
    PaperFit paper;
    std::size_t epochs = 0;  // training epochs
    double drift(const CalibrationRun& run, std::size_t i) const;  // the drift model's radius
};
// `gain`: the traffic gain to use, or fitted (fitTrafficGain) when not given.
FittedModel fitModel(const std::vector<CalibrationRun>& train, double target, double floor,
                     std::optional<double> gain = std::nullopt);

// How a bound did over a set of epochs: how often it covered the error, and its mean over
// the error's mean (above 1 it over-estimates) on the same epochs.
struct BoundTally {
    std::size_t epochs = 0, covered = 0;
    double bound_sum = 0.0, error_sum = 0.0;
    void add(double bound, double error);
    BoundTally& operator+=(const BoundTally& o);
    std::optional<double> coverage() const;        // none without epochs
    std::optional<double> boundOverError() const;  // none without error
};

// Each bound on one run (or a pool of runs). The paper's bounds count every epoch; the run's
// own radius and the scaled graph radius those where the run's radius95_m > 0; the drift
// model those where its radius is > 0.
struct CoverageTally {
    BoundTally paper_cp1;     // C_p sqrt(U) with C_p = 1, the paper's
    BoundTally paper_fitted;  // with the fitted C_p
    BoundTally paper_refit;   // with C_t, C_N and then C_p refitted
    BoundTally run_radius;    // the radius95_m the run wrote
    BoundTally scaled_graph;  // the graph's radius times the fitted scale (graph runs only)
    BoundTally drift;         // the fitted drift model
    bool graph = true;        // every run counted carries the graph's radius
    CoverageTally& operator+=(const CoverageTally& o);
};
CoverageTally tallyCoverage(const CalibrationRun& run, const FittedModel& model);

}  // namespace ndtslam::uncertainty
