#pragma once
#include <functional>

namespace ndtslam::ndt {

struct LineSearchConfig {
    double ftol = 1e-4;  // sufficient decrease (Armijo) constant
    double gtol = 0.9;   // curvature condition constant
    double xtol = 1e-8;  // relative width of the bracket below which the search stops
    double min_width = 0.0;  // absolute bracket width below which the search stops
    double step_min = 0.0;
    double step_max = 0.1;
    int max_evaluations = 10;
};

struct LineSearchResult {
    double step = 0.0;                // accepted step (best evaluated)
    double last_evaluated_step = 0.0; // the step of the last call to phi
    int evaluations = 0;
    bool converged = false;  // strong Wolfe conditions met
};

// More & Thuente (1994) line search for the minimum of phi(alpha), alpha in
// [step_min, step_max], from phi(0) and phi'(0) < 0. `eval(alpha, phi, dphi)` computes phi and its
// derivative at alpha. Returns the best step found (lowest phi among those evaluated).
LineSearchResult moreThuente(double phi0, double dphi0, double alpha0,
                             const LineSearchConfig& config,
                             const std::function<void(double, double&, double&)>& eval);

}  // namespace ndtslam::ndt
