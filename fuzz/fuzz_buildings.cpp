// Building footprints: GeoJSON and KML through GDAL/OGR, CityJSON through our reader
// (readBuildings dispatches on the extension, NDTSLAM_FUZZ_EXT: one target per format).
#include "buildings_check.hpp"
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"

#ifndef NDTSLAM_FUZZ_EXT
#define NDTSLAM_FUZZ_EXT ".geojson"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        ndtslam::fuzz::readAndCheckBuildings(ndtslam::fuzz::inputFile(data, size, NDTSLAM_FUZZ_EXT));
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
