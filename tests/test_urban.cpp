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
#include <map>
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
    // Eq 14 by hand: the mean over the 360 azimuths of the walls' elevation, atan(30 / d) with
    // d = 10 / |sin a| to the near wall, where the ray meets the 1 km long wall at all.
    double sum = 0.0;
    for (int a = 0; a < 360; ++a) {
        const double s = std::abs(std::sin(deg2rad(a))), c = std::abs(std::cos(deg2rad(a)));
        if (s > 0.0 && 10.0 / s * c <= 500.0) sum += rad2deg(std::atan(30.0 * s / 10.0));
    }
    EXPECT_NEAR(j["urbanization_deg"].get<double>(), sum / 360.0, 0.2);
    EXPECT_EQ(j["buildings"].get<int>(), 2);
    const CommandResult bad = runCommand("skyplot --buildings " + tmp.file("nope.geojson") + " --at 0,0,0 --out " + tmp.file("o2"));
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("nope.geojson: no such file"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o2")));
    EXPECT_EQ(runCommand("skyplot --buildings " + tmp.file("c.geojson") + " --out " + tmp.file("o3")).exit_code, 2);
}

namespace {
bool inside(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p) {
    bool in = false;
    for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
        if ((ring[i].y() > p.y()) != (ring[j].y() > p.y()) &&
            p.x() < (ring[j].x() - ring[i].x()) * (p.y() - ring[i].y()) / (ring[j].y() - ring[i].y()) + ring[i].x())
            in = !in;
    return in;
}
}  // namespace

TEST(CityJson, RealModelsLoadInTheirCoordinateSystems) {
    io::Geodetic o;
    urban::BuildingReadOptions dh;
    dh.crs = "EPSG:7415";  // the Den Haag file does not name it (RD New + NAP)
    const auto den_haag = urban::readBuildings(dataPath("buildings/DenHaag_01.cityjson_v0.8.json"), dh, std::nullopt, &o);
    EXPECT_NEAR(o.lat, 52.08, 0.05);  // The Hague
    EXPECT_NEAR(o.lon, 4.30, 0.05);
    const auto rotterdam = urban::readBuildings(dataPath("buildings/Rotterdam_3-20-DELFSHAVEN.cityjson_v0.2.json"), {}, std::nullopt, &o);
    EXPECT_EQ(rotterdam.size(), 853u);  // names EPSG:7415 itself
    EXPECT_NEAR(o.lat, 51.91, 0.05);
    urban::BuildingReadOptions mu;
    mu.crs = "EPSG:31468";  // the file says a dummy EPSG 1234
    EXPECT_EQ(urban::readBuildings(dataPath("buildings/Munich_LOD2_4424_5482_solid.cityjson_v0.1.json"), mu, std::nullopt).size(), 111u);
    EXPECT_THROW(urban::readBuildings(dataPath("buildings/Munich_LOD2_4424_5482_solid.cityjson_v0.1.json"), {}, std::nullopt), Error);

    // Roof heights from the geometry agree with the file's own AbsoluteRidgeHeight attribute.
    std::ifstream f(dataPath("buildings/DenHaag_01.cityjson_v0.8.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    std::map<std::string, double> ridge;
    for (const auto& [id, obj] : j["CityObjects"].items())
        if (obj.contains("attributes") && obj["attributes"].contains("AbsoluteRidgeHeight"))
            ridge[id] = obj["attributes"]["AbsoluteRidgeHeight"].get<double>();
    int compared = 0, agree = 0;
    for (const auto& b : den_haag) {
        const auto it = ridge.find(b.id);
        if (it == ridge.end()) continue;
        ++compared;
        agree += std::abs(b.top - it->second) < 0.05;
    }
    EXPECT_GT(compared, 1000);
    EXPECT_GT(agree, compared * 95 / 100) << agree << " of " << compared;
}

TEST(CityJson, SkyplotAlongAStreetMatchesBruteForceRayMarching) {
    // Mask elevations in Den Haag at street points: exact ray-edge intersection against an
    // independent brute force (march along the ray in 5 cm steps, point-in-polygon).
    urban::BuildingReadOptions dh;
    dh.crs = "EPSG:7415";
    io::Geodetic o;
    const auto b = urban::readBuildings(dataPath("buildings/DenHaag_01.cityjson_v0.8.json"), dh, std::nullopt, &o);
    const urban::BuildingIndex index(b);
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    for (const auto& x : b)
        for (const auto& p : x.rings[0]) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    int tested = 0;
    double sum_u = 0.0;
    for (int k = 0; k < 40 && tested < 3; ++k) {
        const Eigen::Vector2d p = lo + (hi - lo).cwiseProduct(Eigen::Vector2d(0.3 + 0.01 * k, 0.5));
        bool in_building = false;
        for (const auto& x : b) in_building |= inside(x.rings[0], p);
        if (in_building) continue;
        const Eigen::Vector3d rx(p.x(), p.y(), 4.0);  // about 1.5 m above the street (NAP)
        urban::SkyplotConfig cfg;
        cfg.azimuth_step_deg = 10.0;
        cfg.max_range = 150.0;
        const std::vector<double> exact = urban::skyplot(index, rx, cfg);
        const std::vector<int> near = index.near(p, 150.0);
        for (int a = 0; a < 36; ++a) {
            const double az = deg2rad(10.0 * a);
            const Eigen::Vector2d d(std::sin(az), std::cos(az));
            double best = 0.0;
            for (double s = 0.05; s <= 150.0; s += 0.05) {
                const Eigen::Vector2d q = p + s * d;
                for (int i : near)
                    if (b[std::size_t(i)].top > rx.z() && inside(b[std::size_t(i)].rings[0], q))
                        best = std::max(best, rad2deg(std::atan2(b[std::size_t(i)].top - rx.z(), s)));
            }
            // 5 cm steps enter a wall up to 5 cm late: a fraction of a degree at street distances.
            EXPECT_NEAR(exact[std::size_t(a)], best, 0.5) << "point " << k << " azimuth " << 10 * a;
        }
        sum_u += urban::urbanization(exact);
        ++tested;
    }
    EXPECT_EQ(tested, 3);
    EXPECT_GT(sum_u / tested, 5.0);  // a town centre: buildings on most sides
}

TEST(Skyplot, CliAlongATrajectory) {
    // Five epochs walking north along the canyon's centre line, then one in the open 2 km away.
    TempDir tmp;
    writeFile(tmp.file("c.geojson"), geojson(canyon()));
    std::string tum;
    for (int i = 0; i < 5; ++i) tum += std::to_string(i) + " 0 " + std::to_string(20 * i) + " 0 0 0 0 1\n";
    tum += "5 2000 0 0 0 0 0 1\n";
    writeFile(tmp.file("t.tum"), tum);
    std::ostringstream origin;
    origin << std::setprecision(12) << kLat0 << "," << kLon0 << ",0";
    const CommandResult r = runCommand("skyplot --buildings " + tmp.file("c.geojson") + " --trajectory " + tmp.file("t.tum") +
                                       " --origin " + origin.str() + " --out " + tmp.file("out"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream u(tmp.file("out/urbanization.csv"));
    std::string line;
    std::vector<std::string> rows;
    while (std::getline(u, line)) rows.push_back(line);
    ASSERT_EQ(rows.size(), 7u);
    EXPECT_NE(rows.back().find(",sparse"), std::string::npos) << rows.back();  // in the open
    std::ifstream f(tmp.file("out/summary.json"));
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["epochs"].get<int>(), 6);
    EXPECT_NEAR(j["class_share"]["sparse"].get<double>(), 1.0 / 6.0, 1e-9);
    EXPECT_TRUE(std::filesystem::exists(tmp.file("out/urbanization.svg")));
}

#include "ndtslam/urban/traffic.hpp"

namespace {
// Points on the surface of a box (no bottom), 10 cm spacing.
void addBox(PointCloud& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    for (double x = lo.x(); x <= hi.x(); x += 0.1)
        for (double y = lo.y(); y <= hi.y(); y += 0.1) c.points.emplace_back(float(x), float(y), float(hi.z()));
    for (double z = lo.z(); z <= hi.z(); z += 0.1) {
        for (double x = lo.x(); x <= hi.x(); x += 0.1) {
            c.points.emplace_back(float(x), float(lo.y()), float(z));
            c.points.emplace_back(float(x), float(hi.y()), float(z));
        }
        for (double y = lo.y(); y <= hi.y(); y += 0.1) {
            c.points.emplace_back(float(lo.x()), float(y), float(z));
            c.points.emplace_back(float(hi.x()), float(y), float(z));
        }
    }
}
PointCloud street(double car_x) {
    PointCloud c;
    const double g = -1.7;  // sensor 1.7 m above the road
    for (double x = -25; x <= 25; x += 0.3)
        for (double y = -25; y <= 25; y += 0.3) c.points.emplace_back(float(x), float(y), float(g));
    addBox(c, {car_x, 2.0, g}, {car_x + 4.5, 3.8, g + 1.5});   // a car
    addBox(c, {-14.0, -5.0, g}, {-3.0, -2.5, g + 4.5});         // a double-decker bus
    addBox(c, {-15.0, 15.0, g}, {15.0, 15.3, g + 3.0});         // a wall
    addBox(c, {5.0, -8.0, g}, {5.3, -7.7, g + 4.0});            // a pole
    return c;
}
}  // namespace

TEST(Traffic, CountsCarsAndBusesNotWallsAndMarksTheMovingOne) {
    urban::TrafficConfig cfg;
    const auto first = urban::detectVehicles(street(6.0), cfg);
    ASSERT_EQ(first.size(), 2u);
    bool bus = false;
    for (const auto& v : first) bus |= v.height > 4.0 && v.length > 10.0;
    EXPECT_TRUE(bus);
    // 0.1 s later the car is 1 m further (10 m/s); the ego stood still.
    auto second = urban::detectVehicles(street(7.0), cfg);
    ASSERT_EQ(second.size(), 2u);
    urban::markMoving(second, first, Eigen::Isometry3d::Identity(), 0.1, cfg);
    int moving = 0;
    for (const auto& v : second) {
        moving += v.moving;
        if (v.moving) {
            EXPECT_NEAR(v.centre.x(), 9.25, 0.2);  // the car centre
        }
    }
    EXPECT_EQ(moving, 1);
    EXPECT_EQ(urban::trafficClass(3, cfg), "normal");
    EXPECT_EQ(urban::trafficClass(10, cfg), "dense");
    EXPECT_EQ(urban::trafficClass(6.5, cfg), "intermediate");
}

TEST(Skyplot, KmlExtrudedOutlinesWithAbsoluteRoofAltitude) {
    // KML building models store a closed LINESTRING Z outline at the roof altitude
    // (extrude=1, altitudeMode=absolute): --height-from z. The canyon again, roofs at 30 m.
    const GeographicLib::LocalCartesian enu(kLat0, kLon0, 0.0);
    std::ostringstream k;
    k << std::setprecision(12)
      << "<?xml version=\"1.0\" encoding=\"UTF-8\"?><kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document>";
    for (const auto& fp : canyon()) {
        k << "<Placemark><LineString><extrude>1</extrude><altitudeMode>absolute</altitudeMode><coordinates>";
        const auto& ring = fp.rings[0];
        for (std::size_t i = 0; i <= ring.size(); ++i) {
            double lat, lon, h;
            enu.Reverse(ring[i % ring.size()].x(), ring[i % ring.size()].y(), 0.0, lat, lon, h);
            k << lon << "," << lat << ",30 ";
        }
        k << "</coordinates></LineString></Placemark>";
    }
    k << "</Document></kml>";
    TempDir tmp;
    writeFile(tmp.file("c.kml"), k.str());
    urban::BuildingReadOptions o;
    o.height_from_z = true;
    const std::vector<double> m = skyplotOf(tmp.file("c.kml"), o);
    EXPECT_NEAR(m[90], rad2deg(std::atan(3.0)), 0.1);
    EXPECT_NEAR(m[0], 0.0, 1e-9);
}

TEST(Skyplot, OverlappingFootprintsAreSeparateBuildings) {
    // A 60 m tower on a 10 m podium (overlapping footprints): east of the receiver the podium
    // wall is at 10 m and the tower wall at 20 m: the mask is the tower's atan(60/20) = 71.6,
    // above the podium's atan(10/10) = 45.
    TempDir tmp;
    writeFile(tmp.file("t.geojson"), geojson({{{rect(10, -20, 50, 20)}, 10.0}, {{rect(20, -10, 40, 10)}, 60.0}}));
    const auto b = urban::readBuildings(tmp.file("t.geojson"), {}, io::Geodetic{kLat0, kLon0, 0.0});
    EXPECT_EQ(b.size(), 2u);
    const std::vector<double> m = urban::skyplot(urban::BuildingIndex(b), Eigen::Vector3d::Zero(), {});
    EXPECT_NEAR(m[90], rad2deg(std::atan(60.0 / 20.0)), 0.1);
    // Towards the podium's corner beyond the tower's extent the podium alone shows.
    EXPECT_NEAR(m[90 + 60], rad2deg(std::atan2(10.0, 10.0 / std::cos(deg2rad(60.0)))), 0.5);
}

TEST(Traffic, MovingObjectFilterDropsOnlyTheMovingCar) {
    // The ego stands still (identity motion); without all_when_slow only the car that moved goes.
    urban::MovingObjectFilter filter({}, 0.3, false);
    std::size_t removed = 0;
    const PointCloud a = street(6.0), b = street(7.0);
    const PointCloud fa = filter(a, Eigen::Isometry3d::Identity(), 0.1, removed);
    EXPECT_EQ(removed, 0u);  // nothing to compare with yet
    EXPECT_EQ(fa.size(), a.size());
    const PointCloud fb = filter(b, Eigen::Isometry3d::Identity(), 0.1, removed);
    // The car's box (4.5 x 1.8 x 1.5 m, walls every 0.1 m) is gone; bus, wall, pole and road stay.
    std::size_t car = 0;
    for (const auto& p : b.points)
        car += p.x() >= 7.0 - 1e-3 && p.x() <= 11.5 + 1e-3 && p.y() >= 2.0 - 1e-3 && p.y() <= 3.8 + 1e-3 && p.z() > -1.7 + 0.05;
    EXPECT_GE(removed, car);
    EXPECT_LT(removed, car + 400);  // plus the road under the box and its 0.3 m margin
    EXPECT_EQ(fb.size(), b.size() - removed);
    for (const auto& p : fb.points) EXPECT_FALSE(p.x() > 7.2 && p.x() < 11.3 && p.y() > 2.2 && p.y() < 3.6 && p.z() > -1.0);
}

// While the ego is slow every vehicle goes (the bus may be driving along with the ego), and the
// scan without the moving car only comes back beside it: the parked bus is there.
TEST(Traffic, MovingObjectFilterWhenSlowHandsBackTheParkedVehicles) {
    urban::MovingObjectFilter filter;  // all_when_slow
    std::size_t removed = 0;
    PointCloud moving_only;
    const PointCloud a = street(6.0), b = street(7.0);
    filter.apply(a, filter.detect(a), Eigen::Isometry3d::Identity(), 0.1, removed, &moving_only);
    const PointCloud fb = filter.apply(b, filter.detect(b), Eigen::Isometry3d::Identity(), 0.1, removed, &moving_only);
    auto inBus = [](const Eigen::Vector3f& p) {
        return p.x() >= -14.0 && p.x() <= -3.0 && p.y() >= -5.0 && p.y() <= -2.5 && p.z() > -1.5;
    };
    auto inCar = [](const Eigen::Vector3f& p) { return p.x() > 7.2 && p.x() < 11.3 && p.y() > 2.2 && p.y() < 3.6 && p.z() > -1.0; };
    std::size_t bus = 0, bus_kept = 0, bus_alternative = 0;
    for (const auto& p : b.points) bus += inBus(p);
    std::size_t car_left = 0;
    for (const auto& p : fb.points) bus_kept += inBus(p), car_left += inCar(p);
    for (const auto& p : moving_only.points) bus_alternative += inBus(p), car_left += inCar(p);
    EXPECT_EQ(car_left, 0u);
    ASSERT_GT(bus, 100u);
    EXPECT_EQ(bus_kept, 0u);
    EXPECT_EQ(bus_alternative, bus);
    // Without all_when_slow only the moving car goes, and there is no other way to match.
    urban::MovingObjectFilter only_moving({}, 0.3, false);
    only_moving.apply(a, only_moving.detect(a), Eigen::Isometry3d::Identity(), 0.1, removed, &moving_only);
    only_moving.apply(b, only_moving.detect(b), Eigen::Isometry3d::Identity(), 0.1, removed, &moving_only);
    EXPECT_TRUE(moving_only.empty());
}


TEST(Traffic, MovingObjectFilterOnDownsampledScans) {
    // Odometry hands the filter its scans downsampled (0.4 m voxel centroids, a tenth of the
    // points): with movingFilterConfig the moving car is still found and dropped, the bus,
    // wall, pole and road stay.
    const double voxel = 0.4;
    urban::MovingObjectFilter filter(urban::movingFilterConfig(voxel), 0.3, false);
    std::size_t removed = 0;
    const PointCloud a = voxelDownsample(street(6.0), voxel), b = voxelDownsample(street(7.0), voxel);
    filter(a, Eigen::Isometry3d::Identity(), 0.1, removed);
    EXPECT_EQ(removed, 0u);
    const PointCloud fb = filter(b, Eigen::Isometry3d::Identity(), 0.1, removed);
    std::size_t car = 0, kept_bus = 0, bus = 0;
    for (const auto& p : b.points) {
        car += p.x() >= 7.0 && p.x() <= 11.5 && p.y() >= 2.0 && p.y() <= 3.8 && p.z() > -1.5;
        bus += p.x() >= -14.0 && p.x() <= -3.0 && p.y() >= -5.0 && p.y() <= -2.5 && p.z() > -1.5;
    }
    for (const auto& p : fb.points) {
        EXPECT_FALSE(p.x() > 7.3 && p.x() < 11.2 && p.y() > 2.3 && p.y() < 3.5 && p.z() > -1.0) << p.transpose();
        kept_bus += p.x() >= -14.0 && p.x() <= -3.0 && p.y() >= -5.0 && p.y() <= -2.5 && p.z() > -1.5;
    }
    EXPECT_GT(car, 50u);
    EXPECT_GE(removed, car);
    EXPECT_LT(removed, car + 100u);  // plus road centroids under the box and its margin (~80)
    EXPECT_EQ(kept_bus, bus);
    // The raw-scan defaults would split the sparse centroids: cluster voxel and point count.
    EXPECT_NEAR(urban::movingFilterConfig(voxel).cluster_voxel, 0.6, 1e-12);
    EXPECT_EQ(urban::movingFilterConfig(0.0).min_points, urban::TrafficConfig{}.min_points);
}

TEST(Traffic, MovingObjectFilterDropsEveryVehicleWhileTheEgoBarelyMoves) {
    // A vehicle driving along with the ego looks parked while the predicted ego motion is
    // (near) zero: by default every vehicle goes then, the bus too; wall, pole and road stay.
    // Once the ego moves by the prediction, the parked bus stays again.
    const double voxel = 0.4;
    const PointCloud a = voxelDownsample(street(6.0), voxel), b = voxelDownsample(street(7.0), voxel);
    auto inBus = [](const Eigen::Vector3f& p) {
        return p.x() >= -14.0 && p.x() <= -3.0 && p.y() >= -5.0 && p.y() <= -2.5 && p.z() > -1.5;
    };
    std::size_t bus = 0;
    for (const auto& p : b.points) bus += inBus(p);
    ASSERT_GT(bus, 50u);
    std::size_t removed = 0;
    urban::MovingObjectFilter slow(urban::movingFilterConfig(voxel));
    slow(a, Eigen::Isometry3d::Identity(), 0.1, removed);
    const PointCloud fs = slow(b, Eigen::Isometry3d::Identity(), 0.1, removed);
    for (const auto& p : fs.points) EXPECT_FALSE(inBus(p)) << p.transpose();
    EXPECT_LT(fs.size(), b.size() - bus);  // the car went too
    // The ego 0.2 m further by the prediction (2 m/s) and by the scan, nothing else moved:
    // nothing goes.
    urban::MovingObjectFilter moving(urban::movingFilterConfig(voxel));
    const Eigen::Isometry3d step(Eigen::Translation3d(0.2, 0.0, 0.0));
    moving(a, Eigen::Isometry3d::Identity(), 0.1, removed);
    const PointCloud a2 = transformed(a, step.inverse());
    const PointCloud fm = moving(a2, step, 0.1, removed);
    EXPECT_EQ(removed, 0u);
    EXPECT_EQ(fm.size(), a2.size());
}

TEST(Traffic, MovingObjectFilterDropsTheOneSidedFaceOfAVanDrivingAlong) {
    // The ego drives 1 m a scan (10 m/s) along x. A van beside it drives along (the same place
    // in the sensor frame) and shows one side only: a face 6 m long, 2.5 m tall, thinner than a
    // vehicle's 1.2 m minimum width. A fence of the same shape 12 m to the side, static in the
    // world, stands outside the road corridor. The odometry filter (movingFilterConfig) takes
    // the face for a vehicle and drops it as moving; the fence, road, wall and pole stay.
    // Without faces (face_corridor 0) the van is not found at all.
    const double voxel = 0.4, g = -1.7;
    auto scene = [&](double ego_x) {
        PointCloud c;
        for (double x = -25; x <= 25; x += 0.3)
            for (double y = -25; y <= 25; y += 0.3) c.points.emplace_back(float(x), float(y), float(g));
        addBox(c, {2.0, 4.0, g}, {8.0, 4.1, g + 2.5});                               // the van's side
        addBox(c, {-3.0 - ego_x, -12.1, g}, {3.0 - ego_x, -12.0, g + 2.5});          // the fence
        addBox(c, {-15.0 - ego_x, 15.0, g}, {15.0 - ego_x, 15.3, g + 3.0});          // a wall
        addBox(c, {5.0 - ego_x, -8.0, g}, {5.3 - ego_x, -7.7, g + 4.0});             // a pole
        return voxelDownsample(c, voxel);
    };
    auto inVan = [](const Eigen::Vector3f& p) { return p.x() > 1.9 && p.x() < 8.1 && p.y() > 3.9 && p.y() < 4.2 && p.z() > -1.2; };
    auto inFence = [](const Eigen::Vector3f& p) { return p.x() > -4.1 && p.x() < 2.1 && p.y() > -12.2 && p.y() < -11.9 && p.z() > -1.2; };
    const PointCloud a = scene(0.0), b = scene(1.0);
    std::size_t van = 0, fence = 0;
    for (const auto& p : b.points) van += inVan(p), fence += inFence(p);
    ASSERT_GT(van, 30u);
    ASSERT_GT(fence, 30u);
    urban::MovingObjectFilter filter(urban::movingFilterConfig(voxel));
    const Eigen::Isometry3d step(Eigen::Translation3d(1.0, 0.0, 0.0));
    std::size_t removed = 0;
    filter(a, step, 0.1, removed);
    const PointCloud fb = filter(b, step, 0.1, removed);
    std::size_t kept_van = 0, kept_fence = 0;
    for (const auto& p : fb.points) kept_van += inVan(p), kept_fence += inFence(p);
    EXPECT_EQ(kept_van, 0u);
    EXPECT_EQ(kept_fence, fence);
    EXPECT_GE(removed, van);
    EXPECT_LT(removed, van + 60u);  // plus road centroids under the face and its margin
    const auto d = urban::detectVehicles(b, urban::movingFilterConfig(voxel));
    ASSERT_EQ(d.size(), 1u);
    EXPECT_TRUE(d[0].face);
    EXPECT_NEAR(d[0].centre.y(), 4.05, 0.3);
    urban::TrafficConfig boxes = urban::movingFilterConfig(voxel);
    boxes.face_corridor = 0.0;
    EXPECT_TRUE(urban::detectVehicles(b, boxes).empty());
}
