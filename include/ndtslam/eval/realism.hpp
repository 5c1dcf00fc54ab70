#pragma once
// What a LiDAR scan looks like, in numbers a real and a simulated scan can be compared by:
// how far its points are, how much of it is ground, and whether the 2 m cells NDT builds
// (eq 2) are lines, planes or scattered volumes (vegetation, cars, clutter).
#include <cstddef>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::eval {

struct ShapeConfig {
    double cell = 2.0;         // m: cell edge, as NDT's paper-mode resolution
    int min_cell_points = 10;  // cells with fewer points are not classed
    // Eigenvalues e1 <= e2 <= e3 of a cell's covariance: linear when e2 < ratio e3 (one
    // dominant direction), else planar when e1 < ratio e2 (one thin direction), else scattered.
    double ratio = 0.1;
    double ground_cell = 2.0;   // m: columns for the ground
    double ground_band = 0.25;  // m: a column's ground is this far above its lowest point
    // Range bins (m, sensor frame): [0, 10), [10, 20), [20, 40), [40, 80), [80, inf).
    std::vector<double> range_edges = {10.0, 20.0, 40.0, 80.0};
};

struct ScanShape {
    std::size_t points = 0;
    std::vector<double> range_share;  // share of points per range bin (range_edges.size() + 1)
    double ground_share = 0.0;        // share of points in their column's lowest band
    std::size_t cells = 0;            // classed cells
    double linear = 0.0, planar = 0.0, scattered = 0.0;  // shares of the classed cells
};

// The shape of one scan in its sensor frame; NaN points are skipped.
ScanShape scanShape(const PointCloud& scan, const ShapeConfig& config = {});

// Median, 10th and 90th percentile and mean of a sample (all NaN when it is empty).
struct Spread {
    double median, p10, p90, mean;
};
Spread spread(std::vector<double> values);

// A statistic as the realism table prints it: three significant digits, whole numbers from
// 1000 on, "n/a" for NaN.
std::string formatStatistic(double value);

}  // namespace ndtslam::eval
