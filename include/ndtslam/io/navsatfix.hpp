#pragma once
// A sensor_msgs/NavSatFix (a bag's or a subscriber's message; any type with its fields) as a
// GnssFix, without ROS headers here.
#include <cmath>
#include <optional>
#include <type_traits>

#include "ndtslam/io/gnss_io.hpp"

namespace ndtslam::io {

// nullopt for a fix without a position (status below STATUS_FIX) or with NaN; the standard
// deviations from the covariance when it is known and positive.
template <class NavSatFix>
std::optional<GnssFix> gnssFixOf(const NavSatFix& f, double t) {
    using Status = std::decay_t<decltype(f.status)>;
    if (f.status.status < Status::STATUS_FIX) return std::nullopt;
    if (!std::isfinite(f.latitude) || !std::isfinite(f.longitude) || !std::isfinite(f.altitude)) return std::nullopt;
    GnssFix g;
    g.t = t;
    g.lat = f.latitude;
    g.lon = f.longitude;
    g.h = f.altitude;
    const auto& c = f.position_covariance;
    if (f.position_covariance_type != NavSatFix::COVARIANCE_TYPE_UNKNOWN && c[0] > 0 && c[4] > 0 && c[8] > 0) {
        g.sd_e = std::sqrt(c[0]);
        g.sd_n = std::sqrt(c[4]);
        g.sd_u = std::sqrt(c[8]);
    }
    return g;
}

}  // namespace ndtslam::io
