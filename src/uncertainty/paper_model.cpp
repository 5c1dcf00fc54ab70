#include "ndtslam/uncertainty/paper_model.hpp"

#include <algorithm>
#include <cmath>

namespace ndtslam::uncertainty {

PaperUncertainty paperUncertainty(const ndt::RegistrationResult& r, const PaperModelConfig& c) {
    PaperUncertainty u;
    u.U_delta = r.mean_residual_m;  // eq 4
    const double t_c = c.machine_time ? r.time_s
                                      : double(r.iterations) * double(r.num_source_points) * 1e-6;
    u.U_t = c.C_t * t_c;                  // eq 5
    u.U_N = c.C_N * double(r.iterations);  // eq 6
    u.U = u.U_delta + u.U_t + u.U_N;      // eq 7
    const double U = std::max(u.U, 1e-9);
    u.information.setZero();
    u.information.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / (c.C_p * c.C_p * U);     // eq 9
    u.information.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / (c.C_r * c.C_r * U);  // eq 10
    u.reliability_m = c.C_p * std::sqrt(u.U);
    return u;
}

}  // namespace ndtslam::uncertainty
