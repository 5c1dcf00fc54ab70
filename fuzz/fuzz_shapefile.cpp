// Building footprints from a Shapefile through GDAL/OGR: the input is unpacked into the .shp,
// .shx, .dbf and .prj beside each other (shapefile_blob.hpp), then read as `skyplot` reads it.
#include <cstdio>

#include "buildings_check.hpp"
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "shapefile_blob.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto parts = ndtslam::fuzz::unpackShapefile(data, size);
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::string path = ndtslam::fuzz::scratchPath(ndtslam::fuzz::kShapefileParts[i]);
        if (FILE* f = std::fopen(path.c_str(), "wb")) {
            std::fwrite(parts[i].data(), 1, parts[i].size(), f);
            std::fclose(f);
        }
    }
    try {
        ndtslam::fuzz::readAndCheckBuildings(ndtslam::fuzz::scratchPath(".shp"));
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
