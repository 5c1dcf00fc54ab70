#pragma once
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "ndtslam/urban/skyplot.hpp"

namespace ndtslam::sim {

// Deterministic random numbers: std::mt19937_64 is specified bit for bit by the standard, but
// the std distributions are not, so the few we need are written here (same seed -> same city
// on every platform).
class Rng {
public:
    explicit Rng(std::uint64_t seed);
    double uniform(double a = 0.0, double b = 1.0);
    double normal(double mean = 0.0, double sd = 1.0);
    int integer(int lo, int hi);  // inclusive
    bool chance(double p) { return uniform() < p; }

private:
    std::uint64_t state_[4];
    std::uint64_t next();
};

// Counter-based hash (splitmix64 finaliser) for per-ray noise: independent of thread order.
std::uint64_t hash64(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0);
double hashUniform(std::uint64_t h);  // [0, 1)

enum class Urbanization { Sparse, Suburban, Dense };
std::string toString(Urbanization u);

// The city's shape for one urbanization level. Defaults are filled by cityPreset(); every field
// is a plain number so scenario.json can record it.
struct CityConfig {
    Urbanization level = Urbanization::Suburban;
    double block = 70.0;            // m, building block edge (square blocks on a street grid)
    double carriageway = 14.0;      // m, 2 lanes each way of 3.5 m
    double sidewalk = 4.0;          // m each side, kerb at the carriageway edge
    double lot_min = 15.0, lot_max = 30.0;    // m, frontage of one building lot
    double depth_min = 15.0, depth_max = 30.0;
    double height_min = 12.0, height_max = 40.0;  // m above ground
    double setback_min = 2.0, setback_max = 6.0;  // m from the block edge
    double empty_lot = 0.2;         // share of lots without a building
    double tree_spacing = 20.0;     // m along sidewalks (0: none)
    double open_land_trees = 0.0;   // trees per 1000 m^2 of empty lot
    double light_spacing = 30.0;    // m, street lights along every block edge
    // Street texture. Kerbside parking: the share of 6 m bays along the kerbs with a parked
    // car (static scenery: the paper's traffic counts moving vehicles). Hedges: the share of
    // lots fronted by one. Facade units: the share of 4 m facade bays per floor (up to 30 m)
    // with an air-conditioning unit, and of 8 m bays with a balcony. Garden shrubs: bushes in
    // the front gardens.
    double parking_occupancy = 0.3;
    double hedge_share = 0.2;
    double facade_units = 0.3;
    double garden_shrubs = 0.5;     // bushes per 100 m^2 of front garden (between street and house)
    // Hong Kong's streets: the share of 6 m facade bays with a shop sign projecting over the
    // sidewalk (3.5-10 m up), of block edges with pedestrian railings along the kerb, and of
    // street segments with a footbridge or an overhead sign gantry across the carriageway.
    double shop_signs = 0.0;
    // Windows: the share of each 3 m facade bay glazed, on every 3 m floor from 0.9 to 2.3 m
    // above it (a window-to-wall ratio of 0.47 x the share). A beam through a pane returns
    // from the room behind it or not at all (the ray caster's glass).
    double window_share = 0.0;
    double railings = 0.0;
    double footbridges = 0.0;
    double gantries = 0.0;
    // The carriageway's surface: its camber (crossfall from the crown on each street's centre
    // line down to the kerbs; road design guidelines give 2.5 % for asphalt, `simulate
    // --camber`), potholes per km of lane, and a manhole cover every `manhole_spacing` m of
    // street near its centre line, over the sewer.
    double camber = 0.0;
    double potholes_per_km = 10.0;
    double manhole_spacing = 50.0;
    // Front gardens: the share of lots with a front garden fenced along the street (where
    // there is no hedge), and bicycles parked per 100 m of sidewalk.
    double garden_fences = 0.0;
    double bicycles = 0.0;
    double hill_amplitude = 3.0;    // m, ground height variation (slopes of a few percent)
    double hill_wavelength = 500.0; // m
    double ramp_height = 4.0;       // m: one ramp across the city (a smooth step in the ground)
    double ramp_length = 120.0;     // m for 10-90 % of its rise (slope up to ~6 % at 4 m)
    int grid_radius = 4;            // blocks in each direction from the start
};
CityConfig cityPreset(Urbanization level);
// A residential street of the kind KITTI's sequence 00 drives (Karlsruhe): an 11 m carriageway
// with kerbside parking bays mostly taken, 2-3 storey houses behind front gardens with hedges,
// street trees every 12 m. Its urbanization level is sparse. The scene the simulator's realism
// is checked in against KITTI's scans.
CityConfig residentialStreetPreset();

// A solid as a triangle mesh (vertices in the world frame), with a surface reflectivity.
struct Mesh {
    std::vector<Eigen::Vector3f> vertices;
    std::vector<Eigen::Vector3i> triangles;
    float reflectivity = 0.2f;
    void addBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& size, double yaw = 0.0);
    void addPrism(const std::vector<Eigen::Vector2d>& ring, double z0, double z1);
    // A bar of square section `thickness` m from a to b (tubes, rims, pickets).
    void addRod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double thickness);
    // A city bicycle standing at `base` (the ground under its middle), facing `heading`: 0.68 m
    // wheels 1.05 m apart, a diamond frame, saddle and a 0.6 m handlebar.
    void addBicycle(const Eigen::Vector3d& base, double heading);
    // A car standing on the ground at `base`, heading `yaw`: body and a narrower cabin set back.
    void addCar(const Eigen::Vector3d& base, double yaw, double length, double width, double height);
    // Foliage: leaves (equilateral triangles of circumradius `leaf`, random orientation) spread
    // uniformly in an ellipsoid of semi-axes `radii`, as many as make a ray's mean free path
    // inside `free_path` metres (leaf area density 2 / free_path per m^3, a random plate's
    // mean projection being half its area). A scattered volume, as crowns and bushes are to
    // a LiDAR; `seed` picks the leaves.
    void addFoliage(const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, double free_path,
                    double leaf, std::uint64_t seed);
    void append(const Mesh& other);
};

// The drive: a smooth path on the street centre lines, sampled every `step` metres.
struct Path {
    double step = 0.5;
    std::vector<Eigen::Vector2d> xy;  // centre line
    std::vector<double> heading;      // rad, counter-clockwise from east
    std::vector<double> curvature;    // 1/m, positive = left turn
    double length() const { return step * double(xy.size() > 1 ? xy.size() - 1 : 0); }
    // Point at arc length s, `lateral` metres to the left of the centre line, and its heading.
    Eigen::Vector2d at(double s, double lateral, double* heading = nullptr) const;
    double curvatureAt(double s) const;
};

struct City {
    CityConfig config;
    std::vector<urban::Building> buildings;  // footprints + absolute roof heights (ENU z)
    Mesh ground, structures, props;          // ray-casting geometry
    Path route;
    std::vector<double> stop_s;              // arc lengths of traffic-light stops on the route
    std::vector<Eigen::Vector2d> parked_cars;  // centres of the parked cars (static props)
    // The ground mesh's height at (x, y): hills, the ramp and the carriageway's camber.
    double groundHeight(double x, double y) const;
    // The camber's share of it: camber x (half the carriageway - distance to the nearer centre
    // line) on the carriageway, 0 beyond the kerbs.
    double roadCamber(double x, double y) const;
    // The ground's small unevenness (m) at (x, y), fixed in the world: on the carriageway 1 cm
    // at 1 m and 2 cm at 5 m wavelengths (a residential asphalt road) with its potholes and
    // manhole covers, off it 3 cm at 1 m (paving, verges, gardens). The ray caster adds it to
    // the ground mesh.
    double groundRoughness(double x, double y) const;
    // The ground mesh's grid lines on each axis out to +-ext: every `cell` m and along the
    // camber's creases.
    std::vector<double> groundMeshLines(double ext, double cell) const;
    std::uint64_t roughness_seed = 0;
    Eigen::Vector3d groundNormal(double x, double y) const;
    // Per triangle of `structures`: 1 for a building's walls and roof, 0 for what hangs on them.
    std::vector<std::uint8_t> building_faces;
    // Whether a point p on a building wall of normal n lies on a window pane (window_share).
    bool onPane(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const;
    Eigen::AlignedBox2d bounds;
    Eigen::Vector4d hill_phase = Eigen::Vector4d::Zero();
    double ramp_x = 0.0;  // east coordinate of the ramp's middle (it runs north-south)
};

// A city and a route of at least `route_length` metres (random turns at intersections, no
// U-turns, kept within the grid), deterministic in `seed`.
City generateCity(const CityConfig& config, std::uint64_t seed, double route_length);

}  // namespace ndtslam::sim
