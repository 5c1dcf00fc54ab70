// bench/sim_scan: what one simulated scan costs to cast, on one core, per scenario and sensor
// (the budget is about 20 ms), with each of the sensor effects and the street texture the
// realism check needs; the city is built once per scenario and not timed.
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/scenario.hpp"

using namespace ndtslam;

namespace {

double msPerScan(const sim::Scenario& sc, int scans) {
    const sim::LidarSimulator lidar(sc);
    std::size_t points = lidar.scan(0).size();  // warm the caches once
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 1; k <= scans; ++k) points += lidar.scan(k * 5).size();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return points > 0 ? 1e3 * s / scans : 0.0;
}

}  // namespace

int main() {
    tbb::global_control one_core(tbb::global_control::max_allowed_parallelism, 1);
    const double budget = 20.0;
    for (const std::string name : {"exp1-sparse-normal", "exp3-dense-normal", "exp5-suburban-normal",
                                   sim::kRealismScenario}) {
        for (const std::string lidar : {"hdl32e", "hdl64e"}) {
            sim::ScenarioConfig c = sim::scenarioPreset(name);
            c.duration = 30.0;
            c.lidar = sim::lidarPreset(lidar);
            const sim::Scenario sc = sim::makeScenario(c);
            const double ms = msPerScan(sc, 40);
            std::printf("%-22s %-7s %6.1f ms per scan on one core (%.2f x the %.0f ms budget)\n",
                        name.c_str(), lidar.c_str(), ms, ms / budget, budget);
        }
    }
    return 0;
}
