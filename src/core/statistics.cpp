#include "ndtslam/core/statistics.hpp"

#include <algorithm>

namespace ndtslam {

double quantileOfSorted(const std::vector<double>& v, double q) {
    const double pos = q * double(v.size() - 1);
    const std::size_t i = std::size_t(pos);
    const double f = pos - double(i);
    return i + 1 < v.size() ? (1 - f) * v[i] + f * v[i + 1] : v[i];
}

double quantile(std::vector<double> values, double q) {
    std::sort(values.begin(), values.end());
    return quantileOfSorted(values, q);
}

}  // namespace ndtslam
