#pragma once
// What makes a spinning LiDAR's points differ from exact ray hits: per-laser calibration
// residuals, range noise that grows with incidence, returns that fade with reflectivity,
// incidence and range, and mixed pixels at depth edges. LidarSimulator applies them; they are
// separate functions so that each can be checked on its own.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "ndtslam/sim/scenario.hpp"

namespace ndtslam::sim {

// Per laser, in radians: the elevation its points are reported at (with the config's
// elevation bias), and the elevation and azimuth offset its ray really has.
struct LaserTable {
    std::vector<double> reported_elevation, ray_elevation, ray_azimuth_offset;
};
// The lasers' nominal elevations in degrees (the table, or evenly spaced).
std::vector<double> laserElevationsDeg(const LidarConfig& lidar);
LaserTable laserTable(const LidarConfig& lidar, std::uint64_t seed);

// 1-sigma range noise (m) of a return at `range` hitting a surface at incidence with cosine
// `cos_incidence` (1: head on).
double rangeSigma(const LidarConfig& lidar, double range, double cos_incidence);

// Probability that a surface of `reflectivity` at `range` and incidence cosine returns.
double detectionProbability(const LidarConfig& lidar, double reflectivity, double cos_incidence,
                            double range);
// Whether that return happens for a uniform draw u in [0, 1): u < detectionProbability(...),
// with the incidence's power left out where bounds on it already decide (the cast's hot path).
bool returnDetected(const LidarConfig& lidar, double reflectivity, double cos_incidence, double range,
                    double u);

// Mixed pixels along one laser's ring: ranges[j] (<= 0: no return) of consecutive firings.
// Where two neighbouring returns differ by more than `edge` m, the beam whose footprint (of
// the divergence) covers the edge between them (its position uniform in the azimuth step, from
// `u(j)` in [0, 1)) reports a range between the two, by the share of its footprint beyond it.
template <class Uniform>
void mixEdges(std::vector<double>& ranges, double divergence, double azimuth_step, double edge,
              Uniform u) {
    const double half = std::min(0.5, 0.5 * divergence / azimuth_step);  // of one step
    for (std::size_t j = 0; j + 1 < ranges.size(); ++j) {
        const double a = ranges[j], b = ranges[j + 1];
        if (a <= 0.0 || b <= 0.0 || std::abs(a - b) <= edge) continue;
        const double x = u(j);  // the edge's place between the two beams, 0 at beam j
        if (x < half) {
            ranges[j] = a + (b - a) * (half - x) / (2.0 * half);
        } else if (x > 1.0 - half) {
            ranges[j + 1] = b + (a - b) * (x - (1.0 - half)) / (2.0 * half);
            ++j;  // beam j+1 is mixed now: not an edge for the next pair
        }
    }
}

}  // namespace ndtslam::sim
