#pragma once
// Rules shared by every reader of per-point fields (PCD, PLY, PointCloud2 in bags): which
// field names mean time and ring, and when a time field can be used for deskewing.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace ndtslam::io::detail {

// In order of preference. Velodyne `time`, Ouster `t`, Hesai `timestamp`, Livox `offset_time`.
inline const std::vector<std::string>& timeFieldNames() {
    static const std::vector<std::string> names = {"time", "t", "timestamp", "time_stamp",
                                                   "offset_time", "ts"};
    return names;
}
inline const std::vector<std::string>& intensityFieldNames() {
    static const std::vector<std::string> names = {"intensity", "i", "scalar_intensity", "reflectance",
                                                   "reflectivity"};
    return names;
}
inline const std::vector<std::string>& ringFieldNames() {
    static const std::vector<std::string> names = {"ring", "channel", "laser_id", "line"};
    return names;
}

// The longest span of per-point times taken as one sweep (a 5 Hz spinning sensor's 0.2 s).
constexpr double kMaxSweepSpan_s = 0.25;

// Raw time values to seconds: integer fields hold nanoseconds (Ouster `t`, Livox `offset_time`).
inline double timeValueSeconds(double raw, bool integer_field) {
    return integer_field ? raw * 1e-9 : raw;
}

// Appends a ring number; false when the value cannot be one (negative, fractional, NaN or
// above 65535): a reader keeps rings only when every point has one.
inline bool pushRing(std::vector<std::uint16_t>& rings, double raw) {
    const bool ok = raw >= 0.0 && raw <= 65535.0 && raw == std::floor(raw);
    rings.push_back(ok ? std::uint16_t(raw) : std::uint16_t(0));
    return ok;
}

// Turns raw per-point times (seconds) into `out`, times relative to `stamp`, or explains in the
// returned note why they cannot be used (`out` is left empty then). Values above 1e6 s are absolute
// (Hesai): relative to `stamp` when it is finite and they lie within max_span_s of it, else to
// the scan's first point. A field that is constant over the scan says nothing about the
// sweep; one that spans more than max_span_s is not one sweep.
std::string acceptTimes(const std::vector<double>& seconds, const std::string& field, double stamp,
                        double max_span_s, std::vector<float>& out);

}  // namespace ndtslam::io::detail
