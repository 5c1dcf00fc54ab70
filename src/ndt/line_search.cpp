// More & Thuente, "Line search algorithms with guaranteed sufficient decrease", ACM TOMS 1994:
// the safeguarded cubic/quadratic step (their section 4) and the two-stage driver (section 2).
#include "ndtslam/ndt/line_search.hpp"

#include <algorithm>
#include <cmath>

namespace ndtslam::ndt {

namespace {

// Minimiser of the cubic through (a, fa, da) and (b, fb, db).
double cubicStep(double a, double fa, double da, double b, double fb, double db, bool clip0) {
    const double theta = 3.0 * (fa - fb) / (b - a) + da + db;
    const double s = std::max({std::abs(theta), std::abs(da), std::abs(db)});
    double disc = (theta / s) * (theta / s) - (da / s) * (db / s);
    if (clip0) disc = std::max(0.0, disc);
    double gamma = s * std::sqrt(std::max(0.0, disc));
    if (b < a) gamma = -gamma;
    const double p = (gamma - da) + theta;
    const double q = ((gamma - da) + gamma) + db;
    return a + (p / q) * (b - a);
}

struct Interval {
    double stx, fx, dx;  // best step so far
    double sty, fy, dy;  // other end of the interval
    bool brackt = false;
};

// One safeguarded step (the four cases of More-Thuente section 4); updates the interval.
double step(Interval& I, double stp, double fp, double dp, double stpmin, double stpmax) {
    const double sgnd = dp * (I.dx / std::abs(I.dx));
    double stpf;
    if (fp > I.fx) {  // case 1: higher function value, the minimum is bracketed
        const double stpc = cubicStep(I.stx, I.fx, I.dx, stp, fp, dp, false);
        const double stpq =
            I.stx + ((I.dx / ((I.fx - fp) / (stp - I.stx) + I.dx)) / 2.0) * (stp - I.stx);
        stpf = std::abs(stpc - I.stx) < std::abs(stpq - I.stx) ? stpc
                                                                : stpc + (stpq - stpc) / 2.0;
        I.brackt = true;
    } else if (sgnd < 0.0) {  // case 2: derivatives of opposite sign, bracketed
        const double stpc = cubicStep(stp, fp, dp, I.stx, I.fx, I.dx, false);
        const double stpq = stp + (dp / (dp - I.dx)) * (I.stx - stp);
        stpf = std::abs(stpc - stp) > std::abs(stpq - stp) ? stpc : stpq;
        I.brackt = true;
    } else if (std::abs(dp) < std::abs(I.dx)) {  // case 3: derivative decreases in magnitude
        const double theta = 3.0 * (I.fx - fp) / (stp - I.stx) + I.dx + dp;
        const double s = std::max({std::abs(theta), std::abs(I.dx), std::abs(dp)});
        double gamma =
            s * std::sqrt(std::max(0.0, (theta / s) * (theta / s) - (I.dx / s) * (dp / s)));
        if (stp > I.stx) gamma = -gamma;
        const double p = (gamma - dp) + theta;
        const double q = (gamma + (I.dx - dp)) + gamma;
        const double r = p / q;
        double stpc;
        if (r < 0.0 && gamma != 0.0) stpc = stp + r * (I.stx - stp);
        else stpc = stp > I.stx ? stpmax : stpmin;
        const double stpq = stp + (dp / (dp - I.dx)) * (I.stx - stp);
        if (I.brackt) {
            stpf = std::abs(stpc - stp) < std::abs(stpq - stp) ? stpc : stpq;
            if (stp > I.stx) stpf = std::min(stp + 0.66 * (I.sty - stp), stpf);
            else stpf = std::max(stp + 0.66 * (I.sty - stp), stpf);
        } else {
            stpf = std::abs(stpc - stp) > std::abs(stpq - stp) ? stpc : stpq;
            stpf = std::clamp(stpf, stpmin, stpmax);
        }
    } else {  // case 4: derivative does not decrease
        if (I.brackt) stpf = cubicStep(stp, fp, dp, I.sty, I.fy, I.dy, false);
        else stpf = stp > I.stx ? stpmax : stpmin;
    }
    if (fp > I.fx) {
        I.sty = stp, I.fy = fp, I.dy = dp;
    } else {
        if (sgnd < 0.0) I.sty = I.stx, I.fy = I.fx, I.dy = I.dx;
        I.stx = stp, I.fx = fp, I.dx = dp;
    }
    return stpf;
}

}  // namespace

LineSearchResult moreThuente(double phi0, double dphi0, double alpha0,
                             const LineSearchConfig& c,
                             const std::function<void(double, double&, double&)>& eval) {
    LineSearchResult out;
    const double gtest = c.ftol * dphi0;
    double width = c.step_max - c.step_min, width1 = 2.0 * width;
    Interval I{0.0, phi0, dphi0, 0.0, phi0, dphi0, false};
    double stmin = 0.0, stmax = alpha0 + 4.0 * alpha0;
    double stp = std::clamp(alpha0, c.step_min, c.step_max);
    bool stage1 = true;
    double best_step = 0.0, best_phi = phi0;
    for (int k = 0; k < c.max_evaluations; ++k) {
        double f = 0.0, g = 0.0;
        eval(stp, f, g);
        out.evaluations = k + 1;
        out.last_evaluated_step = stp;
        if (f < best_phi || (best_step == 0.0 && f <= best_phi)) best_step = stp, best_phi = f;
        const double ftest = phi0 + stp * gtest;
        if (stage1 && f <= ftest && g >= 0.0) stage1 = false;
        if (f <= ftest && std::abs(g) <= c.gtol * (-dphi0)) {
            out.converged = true;
            best_step = stp;  // satisfies the strong Wolfe conditions
            break;
        }
        if (I.brackt && (stp <= stmin || stp >= stmax)) break;  // rounding errors
        if (I.brackt && stmax - stmin <= c.xtol * stmax) break;
        if (I.brackt && stmax - stmin <= c.min_width) break;  // narrower than the caller cares
        if (stp == c.step_max && f <= ftest && g <= gtest) break;
        if (stp == c.step_min && (f > ftest || g >= gtest)) break;
        if (stage1 && f <= I.fx && f > ftest) {
            // Modified function psi(a) = phi(a) - phi0 - ftol a phi'(0) until stage 2.
            Interval M{I.stx, I.fx - I.stx * gtest, I.dx - gtest, I.sty, I.fy - I.sty * gtest,
                       I.dy - gtest, I.brackt};
            stp = step(M, stp, f - stp * gtest, g - gtest, stmin, stmax);
            I = Interval{M.stx, M.fx + M.stx * gtest, M.dx + gtest, M.sty, M.fy + M.sty * gtest,
                         M.dy + gtest, M.brackt};
        } else {
            stp = step(I, stp, f, g, stmin, stmax);
        }
        if (I.brackt) {
            if (std::abs(I.sty - I.stx) >= 0.66 * width1) stp = I.stx + 0.5 * (I.sty - I.stx);
            width1 = width;
            width = std::abs(I.sty - I.stx);
            stmin = std::min(I.stx, I.sty);
            stmax = std::max(I.stx, I.sty);
        } else {
            stmin = stp + 1.1 * (stp - I.stx);
            stmax = stp + 4.0 * (stp - I.stx);
        }
        stp = std::clamp(stp, c.step_min, c.step_max);
        if (I.brackt && (stp <= stmin || stp >= stmax || stmax - stmin <= c.xtol * stmax))
            stp = I.stx;
        if (!std::isfinite(stp)) break;
    }
    out.step = best_step;
    return out;
}

}  // namespace ndtslam::ndt
