#pragma once
#include <vector>

namespace ndtslam {

// The q-quantile of values sorted ascending (linear between order statistics); `sorted` must
// not be empty.
double quantileOfSorted(const std::vector<double>& sorted, double q);
// The same of values in any order (a sorted copy).
double quantile(std::vector<double> values, double q);

}  // namespace ndtslam
