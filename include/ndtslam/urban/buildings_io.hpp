#pragma once
#include <optional>
#include <string>
#include <vector>

#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/urban/skyplot.hpp"

namespace ndtslam::urban {

struct BuildingReadOptions {
    std::string height_field = "height";  // building height above ground (m)
    std::optional<double> default_height;  // when neither height nor building:levels is set
    bool height_from_z = false;  // roof altitude = the geometry's own Z (KML building models)
    std::string ground_field;    // ground elevation attribute (m); else `ground`
    double ground = 0.0;         // ground elevation in the receiver's vertical datum
    std::string crs;             // "EPSG:NNNN" for files that do not name their CRS
};

// Building footprints with heights through GDAL/OGR (GeoJSON, Shapefile, GeoPackage, KML,
// OSM, ...): polygons, multipolygons and closed line strings; every layer. Coordinates go to
// WGS84 with the layer's CRS (or `crs`, or WGS84 when none), then to ENU about `origin`
// (default: the first vertex). Throws Error naming the file for a missing file, an empty
// layer, missing heights (without default_height) or an invalid geometry.
std::vector<Building> readBuildings(const std::string& path, const BuildingReadOptions& options,
                                    const std::optional<io::Geodetic>& origin,
                                    io::Geodetic* used_origin = nullptr,
                                    std::vector<std::string>* warnings = nullptr);

}  // namespace ndtslam::urban
