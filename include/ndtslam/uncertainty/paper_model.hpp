#pragma once
#include "ndtslam/core/se3.hpp"
#include "ndtslam/ndt/registration.hpp"

namespace ndtslam::uncertainty {

// The seed paper's uncertainty of one NDT match (section 2.2, eq 4-10). Its coefficients are
// "heuristically determined" and not published; ours are documented defaults, fitted later by
// `ndtslam calibrate`.
struct PaperModelConfig {
    double C_t = 1.0;    // eq 5, per second of convergence time
    double C_N = 0.01;   // eq 6, per iteration
    double C_p = 1.0;    // eq 9, translation scale (reliability = C_p sqrt(U), section 4)
    double C_r = 0.05;   // eq 10, rotation scale
    // t_c depends on the machine: by default U_t uses a machine-independent stand-in,
    // C_t x (iterations x source points x 1e-6 s), i.e. a nominal 1 us per point-iteration.
    bool machine_time = false;
};

struct PaperUncertainty {
    double U_delta = 0.0, U_t = 0.0, U_N = 0.0, U = 0.0;
    double reliability_m = 0.0;  // C_p sqrt(U)
    Matrix6d information = Matrix6d::Identity();  // eq 8-10, order [t, r]
};

PaperUncertainty paperUncertainty(const ndt::RegistrationResult& r, const PaperModelConfig& c);

}  // namespace ndtslam::uncertainty
