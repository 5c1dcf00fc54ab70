#pragma once
// Shared by the building readers' targets: what every building a reader keeps must be.
#include <cmath>

#include "ndtslam/urban/buildings_io.hpp"

namespace ndtslam::fuzz {

// Reads `path` as buildings; traps on a kept building the skyplot could not use (no outer
// ring of 3 vertices, or a coordinate or roof that is not finite). Errors are the reader's.
inline void readAndCheckBuildings(const std::string& path) {
    urban::BuildingReadOptions o;
    o.default_height = 10.0;
    for (const urban::Building& b : urban::readBuildings(path, o, std::nullopt)) {
        if (b.rings.empty() || b.rings[0].size() < 3 || !std::isfinite(b.top)) __builtin_trap();
        for (const auto& ring : b.rings)
            for (const auto& v : ring)
                if (!v.allFinite()) __builtin_trap();
    }
}

}  // namespace ndtslam::fuzz
