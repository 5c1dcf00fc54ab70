#include "point_fields.hpp"

#include <algorithm>
#include <cstdio>

namespace ndtslam::io::detail {

namespace {
std::string seconds(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g s", v);
    return buf;
}
}  // namespace

std::string acceptTimes(const std::vector<double>& values, const std::string& field, double stamp,
                        double max_span_s, std::vector<float>& out) {
    out.clear();
    if (values.empty()) return "";
    const std::string what = "time field '" + field + "' ignored: ";
    if (!std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); }))
        return what + "it holds non-finite values";
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    const double first = *lo, span = *hi - *lo;
    if (span < 1e-6) return what + "it has the same value for every point of the scan";
    if (span > max_span_s)
        return what + "it spans " + seconds(span) + ", more than one sweep (" +
               seconds(max_span_s) + ")";
    double origin = 0.0;
    if (std::abs(first) > 1e6)
        origin = std::isfinite(stamp) && std::abs(first - stamp) <= max_span_s ? stamp : first;
    else if (std::abs(first) > max_span_s || std::abs(*hi) > max_span_s)
        return what + "its values are not within " + seconds(max_span_s) + " of the scan's stamp";
    out.reserve(values.size());
    for (double v : values) out.push_back(float(v - origin));
    return "";
}

}  // namespace ndtslam::io::detail
