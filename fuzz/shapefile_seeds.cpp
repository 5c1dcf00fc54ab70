// Seeds of the shapefile target: a GeoJSON of footprints rewritten as a Shapefile by GDAL
// (optionally reprojected), packed into one input (shapefile_blob.hpp).
// usage: shapefile_seeds IN.geojson OUT [EPSG]
#include <gdal_priv.h>
#include <gdal_utils.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include "shapefile_blob.hpp"

namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3 || argc > 4) {
        std::cerr << "usage: shapefile_seeds IN.geojson OUT [EPSG]\n";
        return 2;
    }
    GDALAllRegister();
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("ndtslam-shapefile-seed-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string shp = (dir / "b.shp").string();
    std::vector<std::string> args = {"-f", "ESRI Shapefile", "-nlt", "MULTIPOLYGON", "-skipfailures"};
    if (argc == 4) args.insert(args.end(), {"-t_srs", std::string("EPSG:") + argv[3]});
    std::vector<char*> argp;
    for (std::string& a : args) argp.push_back(a.data());
    argp.push_back(nullptr);
    GDALVectorTranslateOptions* options = GDALVectorTranslateOptionsNew(argp.data(), nullptr);
    GDALDatasetH in = GDALOpenEx(argv[1], GDAL_OF_VECTOR, nullptr, nullptr, nullptr);
    int failed = 0;
    GDALDatasetH out = in ? GDALVectorTranslate(shp.c_str(), nullptr, 1, &in, options, &failed) : nullptr;
    GDALVectorTranslateOptionsFree(options);
    if (in) GDALClose(in);
    if (!out || failed) {
        std::cerr << argv[1] << ": GDAL could not write it as a Shapefile\n";
        std::filesystem::remove_all(dir);
        return 1;
    }
    GDALClose(out);
    std::array<std::string, 4> parts;
    for (std::size_t i = 0; i < parts.size(); ++i)
        parts[i] = slurp(dir / (std::string("b") + ndtslam::fuzz::kShapefileParts[i]));
    std::filesystem::remove_all(dir);
    std::ofstream(argv[2], std::ios::binary) << ndtslam::fuzz::packShapefile(parts);
    return 0;
}
