// The street surface and the street furniture of the simulated city, against values derived
// by hand: the carriageway's camber in the mesh and in the vehicles' poses, potholes and
// manhole covers at their densities, garden fences and bicycles of their stated sizes.
#include <gtest/gtest.h>

#include <cmath>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/scenario.hpp"

using namespace ndtslam;

namespace {

double pitchOf(const sim::CityConfig& c) { return c.block + c.carriageway + 2.0 * c.sidewalk; }

// The residential street with the camber of road design (2.5 %), without hills or the ramp.
sim::CityConfig flatConfig() {
    sim::CityConfig c = sim::residentialStreetPreset();
    c.hill_amplitude = 0.0, c.ramp_height = 0.0, c.camber = 0.025;
    return c;
}

// A scenario whose city is `city`, for casting rays into it (castStatic uses the city only).
sim::Scenario scenarioWith(const sim::City& city) {
    sim::ScenarioConfig cfg = sim::scenarioPreset(sim::kRealismScenario);
    cfg.duration = 1.0;
    sim::Scenario sc = sim::makeScenario(cfg);
    sc.city = city;
    return sc;
}

}  // namespace

// 2.5 % from the crown on the centre line down to the kerbs: 5.5 m x 0.025 = 0.1375 m on the
// residential street's 11 m carriageway; nothing beyond the kerb; a crease between the two
// streets' cambers in an intersection.
TEST(StreetSurface, CamberFallsFromTheCentreLineToTheKerbs) {
    const sim::City city = sim::generateCity(flatConfig(), 1, 300.0);
    const double p = pitchOf(city.config);
    EXPECT_NEAR(city.groundHeight(30.0, p), 0.1375, 1e-9);
    EXPECT_NEAR(city.groundHeight(30.0, p + 2.0), 0.0875, 1e-9);
    EXPECT_NEAR(city.groundHeight(30.0, p - 5.5), 0.0, 1e-9);
    EXPECT_NEAR(city.groundHeight(30.0, p + 8.0), 0.0, 1e-9);    // the sidewalk
    EXPECT_NEAR(city.groundHeight(p + 3.0, p + 1.0), 0.1125, 1e-9);  // 1 m from the nearer line
    // The normal is the height's gradient (central differences off the creases).
    for (const Eigen::Vector2d& q : {Eigen::Vector2d(30.0, p + 2.0), Eigen::Vector2d(30.0, p - 3.0),
                                     Eigen::Vector2d(p + 1.0, 30.0), Eigen::Vector2d(p + 3.0, p + 1.0)}) {
        const double h = 1e-4;
        const double dx = (city.groundHeight(q.x() + h, q.y()) - city.groundHeight(q.x() - h, q.y())) / (2 * h);
        const double dy = (city.groundHeight(q.x(), q.y() + h) - city.groundHeight(q.x(), q.y() - h)) / (2 * h);
        EXPECT_LT((city.groundNormal(q.x(), q.y()) - Eigen::Vector3d(-dx, -dy, 1.0).normalized()).norm(), 1e-6);
    }
}

// The mesh the rays hit is the cambered road: a ray straight down onto the carriageway, on a
// street and in an intersection's four quadrants, lands on groundHeight within 3 mm.
TEST(StreetSurface, TheGroundMeshCarriesTheCamber) {
    sim::CityConfig c = sim::residentialStreetPreset();
    c.potholes_per_km = 0.0, c.manhole_spacing = 0.0, c.camber = 0.025;
    const sim::Scenario sc = scenarioWith(sim::generateCity(c, 1, 300.0));
    const sim::LidarSimulator lidar(sc);
    const double p = pitchOf(c);
    for (const Eigen::Vector2d& q :
         {Eigen::Vector2d(30.0, p), Eigen::Vector2d(33.0, p + 2.5), Eigen::Vector2d(41.0, p - 3.0),
          Eigen::Vector2d(p + 3.0, p + 1.0), Eigen::Vector2d(p - 3.0, p + 1.0),
          Eigen::Vector2d(p + 1.0, p - 4.0), Eigen::Vector2d(p - 2.0, p - 4.5)}) {
        const double z = sc.city.groundHeight(q.x(), q.y());
        const double range = lidar.castStatic({q.x(), q.y(), z + 1.0}, {0.0, 0.0, -1.0});
        EXPECT_NEAR(range, 1.0, 0.003) << q.transpose();
    }
}

// A vehicle rolls with the road: the ego drives 1.75 m left of the crown, where the road
// falls 2.5 % to the left, so its left axis points down by sin(atan(0.025)).
TEST(StreetSurface, VehiclesRollWithTheCamber) {
    sim::ScenarioConfig cfg = sim::scenarioPreset(sim::kRealismScenario);
    cfg.duration = 5.0;
    cfg.camber = 0.025;
    sim::Scenario sc = sim::makeScenario(cfg);
    sc.city.config.hill_amplitude = 0.0, sc.city.config.ramp_height = 0.0;
    const Eigen::Isometry3d T = sc.poseOnRoute(80.0, 1.75, false);
    EXPECT_NEAR(T.linear().col(1).z(), -std::sin(std::atan(0.025)), 1e-4);
    EXPECT_NEAR(T.linear().col(0).z(), 0.0, 1e-4);  // level along the street
}

// Potholes: per 10 m of a 3.5 m lane one with probability 10 / 100, radius uniform in
// 0.15-0.5 m (mean area pi (0.5^3 - 0.15^3) / (3 x 0.35) = 0.364 m^2): 0.104 % of the
// lane, 2-6 cm deep; sampled on the two lanes beside the centre line, where every pothole of
// theirs lies. Covers: one in every 50 m of street, 0.33 m in radius, its middle within 0.5 m
// of the centre line: 0.342 m^2 per 50 m of a 1.66 m band. 40 km of street: 800 potholes
// expected, so their area's spread is 4.6 % (Poisson count and sizes, and the sampling).
TEST(StreetSurface, PotholesAndManholeCoversAtTheirDensities) {
    sim::CityConfig plain = flatConfig();
    plain.potholes_per_km = 0.0, plain.manhole_spacing = 0.0;
    const sim::City smooth = sim::generateCity(plain, 3, 300.0);
    sim::City holed = smooth, covered = smooth;
    holed.config.potholes_per_km = 10.0;
    covered.config.manhole_spacing = 50.0;
    const double p = pitchOf(plain);
    int holes = 0, covers = 0, n = 0, band = 0;
    double deepest = 0.0;
    sim::Rng rng(11);
    for (; n < 2000000; ++n) {  // an east-west street 40 km long
        const double x = rng.uniform(0.0, 40000.0), y = p + rng.uniform(-3.5, 3.5);
        const double hole = holed.groundRoughness(x, y) - smooth.groundRoughness(x, y);
        if (hole < 0.0) ++holes, deepest = std::min(deepest, hole);
        if (std::abs(y - p) < 0.83) {
            ++band;
            covers += covered.groundRoughness(x, y) < smooth.groundRoughness(x, y);
        }
    }
    EXPECT_NEAR(double(holes) / n, 0.1 * 0.364 / 35.0, 0.2 * 0.1 * 0.364 / 35.0);
    EXPECT_GT(deepest, -0.0601);
    EXPECT_LT(deepest, -0.05);
    EXPECT_NEAR(double(covers) / band, 0.342 / (50.0 * 1.66), 0.15 * 0.342 / (50.0 * 1.66));
}

// A picket fence along every front garden: 8 cm pickets 16 cm apart stop half of the rays
// crossing it at knee height; without fences none stop there.
TEST(StreetFurniture, GardenFencesStopHalfTheRaysThroughThem) {
    sim::CityConfig c = flatConfig();
    c.hedge_share = 0.0, c.garden_fences = 1.0, c.bicycles = 0.0, c.garden_shrubs = 0.0;
    sim::CityConfig open = c;
    open.garden_fences = 0.0;
    const auto stopped = [&](const sim::CityConfig& cfg) {
        const sim::Scenario sc = scenarioWith(sim::generateCity(cfg, 1, 300.0));
        const sim::LidarSimulator lidar(sc);
        const double y_edge = cfg.carriageway / 2.0 + cfg.sidewalk;  // a block's south edge
        const double x0 = y_edge;
        int hits = 0, n = 0;
        for (double x = x0 + 1.0; x < x0 + cfg.block - 1.0; x += 0.013, ++n) {
            const double r = lidar.castStatic({x, y_edge - 0.9, 0.5}, {0.0, 1.0, 0.0});
            hits += r > 0.0 && std::abs(r - 1.1) < 0.05;
        }
        return double(hits) / n;
    };
    const double fenced = stopped(c);
    EXPECT_GT(fenced, 0.40);  // pickets 0.5, less where lots meet (0.5 m open at each end)
    EXPECT_LT(fenced, 0.56);  // plus the posts
    EXPECT_LT(stopped(open), 0.02);
}

// A bicycle's size: 2 x 0.525 + 2 x 0.34 = 1.73 m long (plus the rim's thickness), 0.6 m
// across the handlebar, 0.94 m high at the saddle (0.3 + 0.55 + 0.06 + 0.03).
TEST(StreetFurniture, ABicycleHasABicyclesSize) {
    sim::Mesh mesh;
    mesh.addBicycle({10.0, 5.0, 2.0}, 0.0);
    Eigen::AlignedBox3f box;
    for (const Eigen::Vector3f& v : mesh.vertices) box.extend(v);
    const Eigen::Vector3f size = box.sizes();
    EXPECT_GT(size.x(), 1.73);  // the rims' bars stick out by at most their thickness
    EXPECT_LT(size.x(), 1.73 + 2 * 0.035);
    EXPECT_NEAR(size.y(), 0.6, 0.01);  // bars end at their end points
    EXPECT_NEAR(box.min().z(), 2.0, 0.035);
    EXPECT_NEAR(box.max().z() - 2.0, 0.94, 0.01);
}
