// bench/skyplot: skyplot along a 10,000-epoch route through a synthetic city of 5,000 buildings
// (issue target: < 10 s on 2 cores).
#include <chrono>
#include <cstdio>
#include <random>

#include "ndtslam/urban/skyplot.hpp"

using namespace ndtslam;

int main() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> h(10.0, 200.0), size(15.0, 35.0);
    std::vector<urban::Building> buildings;
    for (int i = 0; i < 100; ++i)  // 100 x 50 blocks of 50 m pitch, 15 m streets
        for (int j = 0; j < 50; ++j) {
            const double x = 50.0 * i, y = 50.0 * j, w = size(rng), d = size(rng);
            urban::Building b;
            b.rings.push_back({{x, y}, {x + w, y}, {x + w, y + d}, {x, y + d}});
            b.top = h(rng);
            buildings.push_back(b);
        }
    const urban::BuildingIndex index(buildings);
    std::vector<Eigen::Vector3d> route;
    for (int k = 0; k < 10000; ++k) route.emplace_back(42.5 + 0.45 * k, 42.5 + 1200.0 * (k % 2000 < 1000 ? 0 : 1), 1.5);
    urban::SkyplotConfig cfg;
    const auto t0 = std::chrono::steady_clock::now();
    double sum = 0.0;
    for (const auto& p : route) sum += urban::urbanization(urban::skyplot(index, p, cfg));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%zu buildings, %zu epochs, 1 deg azimuth step, 1 km range: %.2f s (%.2f ms/epoch), mean urbanization %.1f deg\n",
                buildings.size(), route.size(), s, 1e3 * s / double(route.size()), sum / double(route.size()));
    return 0;
}
