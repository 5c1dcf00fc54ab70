#include "ndtslam/uncertainty/calibration.hpp"

#include <algorithm>
#include <cmath>

namespace ndtslam::uncertainty {

void driftNeeds(const CalibrationRun& j, double floor, double gain, std::vector<double>& out) {
    for (std::size_t i = 0; i < j.err.size(); ++i)
        if (j.dist[i] > 0.0)
            out.push_back(std::max(0.0, j.err[i] - floor) /
                          (j.dist[i] * std::exp(gain * j.moving[i])));
}

double fitTrafficGain(const std::vector<CalibrationRun>& runs, double floor, double target) {
    std::vector<std::string> names;
    std::vector<std::size_t> group_of;  // per run: its index in names
    for (const auto& j : runs) {
        const std::string& g = j.group.empty() ? j.name : j.group;
        const auto it = std::find(names.begin(), names.end(), g);
        group_of.push_back(std::size_t(it - names.begin()));
        if (it == names.end()) names.push_back(g);
    }
    bool traffic = false;
    for (const auto& j : runs)
        traffic = traffic ||
                  std::any_of(j.moving.begin(), j.moving.end(), [](double m) { return m > 0.0; });
    if (names.size() < 2 || !traffic) return 0.0;
    double best = 0.0, best_var = 1e300;
    for (int step = -200; step <= 200; ++step) {
        const double gain = 0.005 * step;
        std::vector<std::vector<double>> needs(names.size());
        for (std::size_t r = 0; r < runs.size(); ++r)
            driftNeeds(runs[r], floor, gain, needs[group_of[r]]);
        std::vector<double> logs;
        for (const auto& need : needs) {
            const double q = need.empty() ? 0.0 : quantile(need, target);
            if (q > 0.0) logs.push_back(std::log(q));
        }
        if (logs.size() < 2) continue;
        double mean = 0.0, var = 0.0;
        for (double l : logs) mean += l / double(logs.size());
        for (double l : logs) var += (l - mean) * (l - mean);
        if (var < best_var - 1e-12) best_var = var, best = gain;
    }
    return best;
}

double paperRootU(const CalibrationRun& j, std::size_t i, double f_t, double f_n) {
    const double u = j.sqrt_u[i] * j.sqrt_u[i] + (f_t - 1.0) * j.u_t[i] + (f_n - 1.0) * j.u_n[i];
    return std::sqrt(std::max(u, 1e-12));
}

// F(x) = erf(sqrt(x/2)) - sqrt(2x/pi) e^(-x/2), inverted by bisection.
double chi2Quantile3(double p) {
    double lo = 0.0, hi = 100.0;
    for (int it = 0; it < 100; ++it) {
        const double x = 0.5 * (lo + hi);
        const double F =
            std::erf(std::sqrt(x / 2.0)) - std::sqrt(2.0 * x / M_PI) * std::exp(-x / 2.0);
        (F < p ? lo : hi) = x;
    }
    return 0.5 * (lo + hi);
}

PaperFit fitPaper(const std::vector<CalibrationRun>& runs, double target) {
    PaperFit best;
    double best_mean = 1e300;
    std::vector<double> factors = {1.0, 0.0};  // the runs' own first: it stays on a tie
    for (int k = -6; k <= 10; ++k)
        if (k != 0) factors.push_back(std::ldexp(1.0, k));
    for (double f_t : factors)
        for (double f_n : factors) {
            std::vector<double> need;
            double sum_root = 0.0;
            for (const CalibrationRun& j : runs)
                for (std::size_t i = 0; i < j.err.size(); ++i) {
                    const double r = paperRootU(j, i, f_t, f_n);
                    need.push_back(j.err[i] / r);
                    sum_root += r;
                }
            const double cp = quantile(need, target);
            const double mean = cp * sum_root / double(need.size());
            if (mean < best_mean * (1.0 - 1e-9))
                best_mean = mean, best.f_t = f_t, best.f_n = f_n, best.cp = cp;
        }
    best.c_t = best.f_t * runs.front().run_ct;
    best.c_n = best.f_n * runs.front().run_cn;
    std::vector<double> need_r;
    for (const CalibrationRun& j : runs)
        for (std::size_t i = 0; i < j.err.size(); ++i)
            if (std::isfinite(j.rot[i]))
                need_r.push_back(j.rot[i] / paperRootU(j, i, best.f_t, best.f_n));
    best.rot_epochs = need_r.size();
    best.c_r = NAN;
    if (!need_r.empty()) best.c_r = quantile(need_r, target) / std::sqrt(chi2Quantile3(target));
    return best;
}

}  // namespace ndtslam::uncertainty
