// Skyplot (eq 13) and urbanization (eq 14) against hand-derived geometry.
#include <gtest/gtest.h>
#include <gdal.h>
#include <ogrsf_frmts.h>

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/urban/buildings_io.hpp"
#include "ndtslam/urban/skyplot.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {
const double kLat0 = 22.2988, kLon0 = 114.1722;  // Tsim Sha Tsui

struct Footprint {
    std::vector<std::vector<Eigen::Vector2d>> rings;  // ENU
    double height;
};

// GeoJSON in lon/lat of ENU footprints about (kLat0, kLon0, 0).
std::string geojson(const std::vector<Footprint>& fps, bool with_height = true) {
    const GeographicLib::LocalCartesian enu(kLat0, kLon0, 0.0);
    std::ostringstream s;
    s << std::setprecision(12) << "{\"type\":\"FeatureCollection\",\"features\":[";
    for (std::size_t i = 0; i < fps.size(); ++i) {
        s << (i ? "," : "") << "{\"type\":\"Feature\",\"properties\":{";
        if (with_height) s << "\"height\":" << fps[i].height;
        s << "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[";
        for (std::size_t r = 0; r < fps[i].rings.size(); ++r) {
            s << (r ? "," : "") << "[";
            const auto& ring = fps[i].rings[r];
            for (std::size_t k = 0; k <= ring.size(); ++k) {
                const Eigen::Vector2d& p = ring[k % ring.size()];
                double lat, lon, h;
                enu.Reverse(p.x(), p.y(), 0.0, lat, lon, h);
                s << (k ? "," : "") << "[" << lon << "," << lat << "]";
            }
            s << "]";
        }
        s << "]}}";
    }
    s << "]}";
    return s.str();
}

std::vector<Eigen::Vector2d> rect(double x0, double y0, double x1, double y1) {
    return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// A street 20 m wide running north, 30 m buildings on both sides, 1 km long.
std::vector<Footprint> canyon() {
    return {{{rect(10, -500, 30, 500)}, 30.0}, {{rect(-30, -500, -10, 500)}, 30.0}};
}

std::vector<double> skyplotOf(const std::string& path, const urban::BuildingReadOptions& o = {}) {
    const auto b = urban::readBuildings(path, o, io::Geodetic{kLat0, kLon0, 0.0});
    return urban::skyplot(urban::BuildingIndex(b), Eigen::Vector3d::Zero(), {});
}
}  // namespace

TEST(Skyplot, StreetCanyonMatchesAtanOfHeightOverHalfWidth) {
    TempDir tmp;
    writeFile(tmp.file("c.geojson"), geojson(canyon()));
    const std::vector<double> m = skyplotOf(tmp.file("c.geojson"));
    ASSERT_EQ(m.size(), 360u);
    const double expected = rad2deg(std::atan(30.0 / 10.0));  // the paper's alpha = atan(H/W)
    EXPECT_NEAR(m[90], expected, 0.1);   // east, perpendicular to the street
    EXPECT_NEAR(m[270], expected, 0.1);  // west
    EXPECT_NEAR(m[0], 0.0, 1e-9);        // along it
    EXPECT_NEAR(m[180], 0.0, 1e-9);
    // 45 deg off the street: the wall is hit at 10 / sin 45 = 14.1 m.
    EXPECT_NEAR(m[45], rad2deg(std::atan(30.0 / (10.0 / std::sin(deg2rad(45))))), 0.1);
}

TEST(Skyplot, OpenFieldAndLowBuildingsGiveZero) {
    TempDir tmp;
    // One building 5 km away (beyond the 1 km range) and one lower than the receiver.
    writeFile(tmp.file("o.geojson"), geojson({{{rect(5000, 0, 5020, 20)}, 100.0}, {{rect(50, 0, 60, 10)}, 1.0}}));
    const auto b = urban::readBuildings(tmp.file("o.geojson"), {}, io::Geodetic{kLat0, kLon0, 0.0});
    const std::vector<double> m = urban::skyplot(urban::BuildingIndex(b), Eigen::Vector3d(0, 0, 1.5), {});
    EXPECT_DOUBLE_EQ(urban::urbanization(m), 0.0);
    EXPECT_EQ(urban::urbanClass(0.0, {}), "sparse");
}

TEST(Skyplot, RingOfBuildingsGivesAConstantMask) {
    // An annulus (outer 40 m, hole 20 m) 20 m high around the receiver: 45 deg everywhere.
    std::vector<Eigen::Vector2d> outer, inner;
    for (int k = 0; k < 720; ++k) {
        const double a = deg2rad(0.5 * k);
        outer.emplace_back(40 * std::cos(a), 40 * std::sin(a));
        inner.emplace_back(20 * std::cos(a), 20 * std::sin(a));
    }
    TempDir tmp;
    writeFile(tmp.file("r.geojson"), geojson({{{outer, inner}, 20.0}}));
    const std::vector<double> m = skyplotOf(tmp.file("r.geojson"));
    for (double e : m) EXPECT_NEAR(e, 45.0, 0.05);
    EXPECT_NEAR(urban::urbanization(m), 45.0, 0.05);
    EXPECT_EQ(urban::urbanClass(urban::urbanization(m), {}), "sub-urban");
    EXPECT_EQ(urban::urbanClass(50.0, {}), "dense-urban");
}

TEST(Skyplot, ProjectedShapefileGivesTheSameSkyplotAsLatLonGeoJson) {
    TempDir tmp;
    writeFile(tmp.file("c.geojson"), geojson(canyon()));
    // Rewrite the same footprints as a Shapefile in UTM 50N (EPSG:32650) with OGR.
    GDALAllRegister();
    GDALDataset* src = static_cast<GDALDataset*>(GDALOpenEx(tmp.file("c.geojson").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
    ASSERT_NE(src, nullptr);
    GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("ESRI Shapefile");
    GDALDataset* dst = drv->Create(tmp.file("c.shp").c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    ASSERT_NE(dst, nullptr);
    OGRSpatialReference utm;
    utm.importFromEPSG(32650);
    OGRLayer* out = dst->CreateLayer("c", &utm, wkbPolygon, nullptr);
    OGRFieldDefn fd("height", OFTReal);
    out->CreateField(&fd);
    OGRLayer* in = src->GetLayer(0);
    OGRSpatialReference wgs;
    wgs.importFromEPSG(4326);
    wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRCoordinateTransformation* ct = OGRCreateCoordinateTransformation(&wgs, &utm);
    for (OGRFeature* f = in->GetNextFeature(); f; f = in->GetNextFeature()) {
        OGRGeometry* g = f->GetGeometryRef()->clone();
        g->transform(ct);
        OGRFeature* o = OGRFeature::CreateFeature(out->GetLayerDefn());
        o->SetField("height", f->GetFieldAsDouble("height"));
        o->SetGeometryDirectly(g);
        ASSERT_EQ(out->CreateFeature(o), OGRERR_NONE);
        OGRFeature::DestroyFeature(o);
        OGRFeature::DestroyFeature(f);
    }
    OCTDestroyCoordinateTransformation(ct);
    GDALClose(dst);
    GDALClose(src);
    const std::vector<double> a = skyplotOf(tmp.file("c.geojson"));
    const std::vector<double> b = skyplotOf(tmp.file("c.shp"));
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], 0.05) << k;
}

TEST(Skyplot, BadInputsAreErrors) {
    TempDir tmp;
    EXPECT_THROW(skyplotOf(tmp.file("none.geojson")), Error);
    writeFile(tmp.file("noh.geojson"), geojson(canyon(), false));
    try {
        skyplotOf(tmp.file("noh.geojson"));
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no 'height'"), std::string::npos) << e.what();
    }
    urban::BuildingReadOptions o;
    o.default_height = 12.0;  // or a default height
    EXPECT_NEAR(skyplotOf(tmp.file("noh.geojson"), o)[90], rad2deg(std::atan(12.0 / 10.0)), 0.1);
    writeFile(tmp.file("empty.geojson"), "{\"type\":\"FeatureCollection\",\"features\":[]}");
    EXPECT_THROW(skyplotOf(tmp.file("empty.geojson")), Error);
    writeFile(tmp.file("junk.geojson"), "{ not json");
    EXPECT_THROW(skyplotOf(tmp.file("junk.geojson")), Error);
}

TEST(Skyplot, CliWritesSkyplotAndSummary) {
    TempDir tmp;
    writeFile(tmp.file("c.geojson"), geojson(canyon()));
    std::ostringstream llh;
    llh << std::setprecision(12) << kLat0 << "," << kLon0 << ",0";
    const CommandResult r = runCommand("skyplot --buildings " + tmp.file("c.geojson") + " --at-llh " + llh.str() +
                                       " --out " + tmp.file("out"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(listFiles(tmp.file("out")),
              (std::vector<std::string>{"skyplot.csv", "skyplot.svg", "summary.json", "urbanization.csv"}));
    std::ifstream f(tmp.file("out/summary.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_GT(j["urbanization_deg"].get<double>(), 15.0);
    EXPECT_EQ(j["buildings"].get<int>(), 2);
    const CommandResult bad = runCommand("skyplot --buildings " + tmp.file("nope.geojson") + " --at 0,0,0 --out " + tmp.file("o2"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("nope.geojson: no such file"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o2")));
    EXPECT_EQ(runCommand("skyplot --buildings " + tmp.file("c.geojson") + " --out " + tmp.file("o3")).exit_code, 2);
}
