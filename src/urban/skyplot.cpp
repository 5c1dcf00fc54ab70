// Degree of urbanization from 3D building models (seed paper section 3, eq 13-14, Figure 3).
#include "ndtslam/urban/skyplot.hpp"

#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::urban {

BuildingIndex::BuildingIndex(std::vector<Building> buildings, double cell)
    : buildings_(std::move(buildings)), cell_(cell) {
    if (buildings_.empty()) return;
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const Building& b : buildings_)
        for (const auto& r : b.rings)
            for (const auto& p : r) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    min_ = lo;
    nx_ = std::max(1, int(std::ceil((hi.x() - lo.x()) / cell_)) + 1);
    ny_ = std::max(1, int(std::ceil((hi.y() - lo.y()) / cell_)) + 1);
    if (double(nx_) * double(ny_) > 4e6) {  // huge extent: coarser cells
        cell_ = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / 2000.0;
        nx_ = int(std::ceil((hi.x() - lo.x()) / cell_)) + 1;
        ny_ = int(std::ceil((hi.y() - lo.y()) / cell_)) + 1;
    }
    grid_.assign(std::size_t(nx_) * std::size_t(ny_), {});
    for (std::size_t i = 0; i < buildings_.size(); ++i) {
        Eigen::Vector2d blo(1e300, 1e300), bhi(-1e300, -1e300);
        for (const auto& r : buildings_[i].rings)
            for (const auto& p : r) blo = blo.cwiseMin(p), bhi = bhi.cwiseMax(p);
        const int x0 = int((blo.x() - min_.x()) / cell_), x1 = int((bhi.x() - min_.x()) / cell_);
        const int y0 = int((blo.y() - min_.y()) / cell_), y1 = int((bhi.y() - min_.y()) / cell_);
        for (int x = x0; x <= x1; ++x)
            for (int y = y0; y <= y1; ++y) grid_[std::size_t(y) * std::size_t(nx_) + std::size_t(x)].push_back(int(i));
    }
}

std::vector<int> BuildingIndex::near(const Eigen::Vector2d& p, double radius) const {
    std::vector<int> out;
    if (buildings_.empty()) return out;
    const int x0 = std::max(0, int(std::floor((p.x() - radius - min_.x()) / cell_)));
    const int x1 = std::min(nx_ - 1, int(std::floor((p.x() + radius - min_.x()) / cell_)));
    const int y0 = std::max(0, int(std::floor((p.y() - radius - min_.y()) / cell_)));
    const int y1 = std::min(ny_ - 1, int(std::floor((p.y() + radius - min_.y()) / cell_)));
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
            for (int i : grid_[std::size_t(y) * std::size_t(nx_) + std::size_t(x)]) out.push_back(i);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::vector<double> skyplot(const BuildingIndex& index, const Eigen::Vector3d& rx,
                            const SkyplotConfig& config) {
    if (!(config.azimuth_step_deg > 0.0 && config.azimuth_step_deg <= 90.0))
        throw Error("--azimuth-step", "must be in (0, 90] degrees");
    const int n = int(std::lround(360.0 / config.azimuth_step_deg));
    std::vector<double> mask(std::size_t(n), 0.0);
    // Ray directions: azimuth clockwise from north -> ENU (east, north).
    std::vector<Eigen::Vector2d> dir(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        const double az = deg2rad(k * config.azimuth_step_deg);
        dir[std::size_t(k)] = Eigen::Vector2d(std::sin(az), std::cos(az));
    }
    const Eigen::Vector2d o = rx.head<2>();
    const double step = deg2rad(config.azimuth_step_deg);
    for (int bi : index.near(o, config.max_range)) {
        const Building& b = index.buildings()[std::size_t(bi)];
        const double dh = b.top - rx.z();
        if (dh <= 0.0) continue;
        for (const auto& ring : b.rings) {
            for (std::size_t e = 0; e < ring.size(); ++e) {
                const Eigen::Vector2d a = ring[e] - o, c = ring[(e + 1) % ring.size()] - o;
                if (a.norm() > config.max_range && c.norm() > config.max_range &&
                    (a - c).norm() < config.max_range)
                    continue;
                // Azimuths (clockwise from north) the edge spans, the short way round.
                double t0 = std::atan2(a.x(), a.y()), t1 = std::atan2(c.x(), c.y());
                double span = t1 - t0;
                while (span > kPi) span -= 2 * kPi;
                while (span < -kPi) span += 2 * kPi;
                if (span < 0) std::swap(t0, t1), span = -span;
                const int k0 = int(std::ceil((t0 - 1e-12) / step));
                const int k1 = int(std::floor((t0 + span + 1e-12) / step));
                const Eigen::Vector2d ed = c - a;
                for (int kk = k0; kk <= k1; ++kk) {
                    const int k = ((kk % n) + n) % n;
                    const Eigen::Vector2d& d = dir[std::size_t(k)];
                    // Ray o + s d meets edge a + u (c - a): solve s d - u ed = a.
                    const double den = d.x() * (-ed.y()) - d.y() * (-ed.x());
                    if (std::abs(den) < 1e-12) continue;
                    const double s = (a.x() * (-ed.y()) - a.y() * (-ed.x())) / den;
                    const double u = (d.x() * a.y() - d.y() * a.x()) / den;
                    if (s <= 1e-6 || u < -1e-9 || u > 1.0 + 1e-9 || s > config.max_range) continue;
                    const double el = rad2deg(std::atan2(dh, s));
                    double& m = mask[std::size_t(k)];
                    if (el > m) m = el;
                }
            }
        }
    }
    return mask;
}

double urbanization(const std::vector<double>& mask) {
    if (mask.empty()) return 0.0;
    double s = 0.0;
    for (double m : mask) s += m;
    return s / double(mask.size());  // eq 14
}

std::string urbanClass(double u, const SkyplotConfig& c) {
    if (u < c.sparse_max_deg) return "sparse";
    if (u <= c.suburban_max_deg) return "sub-urban";
    return "dense-urban";
}

RouteSkyplot routeSkyplot(const BuildingIndex& index, const std::vector<Eigen::Vector3d>& receivers,
                          const SkyplotConfig& config) {
    RouteSkyplot r;
    if (receivers.empty()) throw Error("skyplot", "no receiver positions");
    for (const Eigen::Vector3d& p : receivers) {
        const std::vector<double> m = skyplot(index, p, config);
        if (r.mean_mask.empty()) r.mean_mask.assign(m.size(), 0.0);
        for (std::size_t k = 0; k < m.size(); ++k) r.mean_mask[k] += m[k];
        r.urbanization.push_back(urbanization(m));
        r.classes.push_back(urbanClass(r.urbanization.back(), config));
    }
    for (double& v : r.mean_mask) v /= double(receivers.size());
    for (double v : r.urbanization) r.mean_urbanization += v;
    r.mean_urbanization /= double(receivers.size());
    r.mean_class = urbanClass(r.mean_urbanization, config);
    return r;
}

double RouteSkyplot::classShare(const std::string& cls) const {
    if (classes.empty()) return 0.0;
    return double(std::count(classes.begin(), classes.end(), cls)) / double(classes.size());
}

}  // namespace ndtslam::urban
