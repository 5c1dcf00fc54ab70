#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

namespace ndtslam::urban {

// A building in the local ENU frame: footprint ring(s) (x east, y north; closed implicitly)
// and the roof's absolute height (same vertical datum as the receiver).
struct Building {
    std::vector<std::vector<Eigen::Vector2d>> rings;  // outer ring first, holes after
    double top = 0.0;                                 // m, absolute
    std::string id;
};

struct SkyplotConfig {
    double azimuth_step_deg = 1.0;
    double max_range = 1000.0;  // m: buildings farther away are ignored
    // Classes of the seed paper's Table 1 (mean mask elevation, deg).
    double sparse_max_deg = 15.0, suburban_max_deg = 46.0;
};

// Uniform-grid index over building bounding boxes: a query touches only nearby buildings.
class BuildingIndex {
public:
    BuildingIndex(std::vector<Building> buildings, double cell = 50.0);
    const std::vector<Building>& buildings() const { return buildings_; }
    std::vector<int> near(const Eigen::Vector2d& p, double radius) const;

private:
    std::vector<Building> buildings_;
    double cell_;
    Eigen::Vector2d min_ = Eigen::Vector2d::Zero();
    int nx_ = 0, ny_ = 0;
    std::vector<std::vector<int>> grid_;
};

// Eq 13: mask elevation (deg) per azimuth (clockwise from north, 0, step, ...): the largest
// atan((H_top - h) / d) over building walls crossed by the horizontal ray at distance d
// (exact ray-polygon intersection; 0 where nothing is hit or buildings are below the receiver).
std::vector<double> skyplot(const BuildingIndex& index, const Eigen::Vector3d& receiver,
                            const SkyplotConfig& config);

// Eq 14: mean mask elevation over all azimuths, and its class.
double urbanization(const std::vector<double>& mask);
std::string urbanClass(double urbanization_deg, const SkyplotConfig& config);

// Skyplots along a route (receivers with absolute heights, in the buildings' frame): the mean
// mask elevation per azimuth step over the route (the paper's Figure 3), each receiver's
// urbanization (eq 14) and class, and the route's mean urbanization and its class.
struct RouteSkyplot {
    std::vector<double> mean_mask;
    std::vector<double> urbanization;
    std::vector<std::string> classes;
    double mean_urbanization = 0.0;
    std::string mean_class;
    double classShare(const std::string& cls) const;  // share of receivers in the class
};
RouteSkyplot routeSkyplot(const BuildingIndex& index, const std::vector<Eigen::Vector3d>& receivers,
                          const SkyplotConfig& config);

}  // namespace ndtslam::urban
