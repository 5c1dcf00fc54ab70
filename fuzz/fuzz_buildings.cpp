// Building footprints through GDAL/OGR (GeoJSON here; GDAL picks the driver from the content).
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/urban/buildings_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = ndtslam::fuzz::inputFile(data, size, ".geojson");
    try {
        ndtslam::urban::BuildingReadOptions o;
        o.default_height = 10.0;
        ndtslam::urban::readBuildings(path, o, std::nullopt);
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
