// The city's ground: the hills and the ramp, the carriageway's camber (both in the mesh), and
// what the ray caster adds to the mesh as a height offset: the unevenness of asphalt and
// paving, potholes and manhole covers.
#include <algorithm>
#include <cmath>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/city.hpp"

namespace ndtslam::sim {

namespace {

// The ramp: H/2 (1 + tanh((x - x0) / w)), whose 10-90 % rise spans 2 atanh(0.8) w = 2.197 w.
double rampWidth(const CityConfig& c) { return std::max(1.0, c.ramp_length / 2.197); }

double gridPitch(const CityConfig& c) { return c.block + c.carriageway + 2.0 * c.sidewalk; }

// Signed offset of coordinate v from the nearest street centre line of the grid.
double offsetFromLine(double v, double pitch) { return v - pitch * std::round(v / pitch); }

// Value noise: hashed lattice values (uniform in [-1, 1], sd 0.577) on a `cell` m grid,
// blended smoothly in between; returns about unit standard deviation.
double valueNoise(double x, double y, double cell, std::uint64_t seed) {
    const double u = x / cell, v = y / cell;
    const double fu = std::floor(u), fv = std::floor(v);
    const auto at = [&](double i, double j) {
        return 2.0 * hashUniform(hash64(seed, std::uint64_t(std::int64_t(i)), std::uint64_t(std::int64_t(j)))) - 1.0;
    };
    const auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
    const double a = smooth(u - fu), b = smooth(v - fv);
    const double top = at(fu, fv) * (1 - a) + at(fu + 1, fv) * a;
    const double bottom = at(fu, fv + 1) * (1 - a) + at(fu + 1, fv + 1) * a;
    return (top * (1 - b) + bottom * b) / 0.45;  // blending shrinks the lattice's sd to ~0.45
}

// A point in the frame of the street whose centre line is nearest: along the street, across
// it from the centre line, which street (axis 0 runs east-west, 1 north-south; line = grid
// index), and whether it lies on the carriageway.
struct StreetPlace {
    double along = 0.0, across = 0.0;
    std::uint64_t axis = 0, line = 0;
    bool road = false;
    std::uint64_t street() const { return axis * 0x10000 + line; }
};

StreetPlace streetPlace(double x, double y, const CityConfig& c) {
    const double pitch = gridPitch(c);
    const double ox = offsetFromLine(x, pitch), oy = offsetFromLine(y, pitch);
    StreetPlace s;
    if (std::abs(oy) <= std::abs(ox)) s.along = x, s.across = oy, s.axis = 0, s.line = std::uint64_t(std::llround(y / pitch));
    else s.along = y, s.across = ox, s.axis = 1, s.line = std::uint64_t(std::llround(x / pitch));
    s.road = std::abs(s.across) < c.carriageway / 2.0;
    return s;
}

// A manhole cover (0.66 m across, the frame of a 600 mm opening) in each `spacing` m of a
// street, near its centre line where the sewer runs; settled 0-2 cm below the asphalt.
double manholeOffset(const StreetPlace& s, double spacing, std::uint64_t seed) {
    if (spacing <= 0.0 || std::abs(s.across) > 0.5 + 0.33) return 0.0;  // no cover this far out
    const double seg = std::floor(s.along / spacing);
    const std::uint64_t h = hash64(seed, s.street(), std::uint64_t(std::int64_t(seg)));
    const double centre = (seg + 0.1 + 0.8 * hashUniform(h)) * spacing;
    const double lateral = 0.5 * (2.0 * hashUniform(hash64(h, 1)) - 1.0);
    const double r2 = (s.along - centre) * (s.along - centre) + (s.across - lateral) * (s.across - lateral);
    return r2 < 0.33 * 0.33 ? -0.02 * hashUniform(hash64(h, 2)) : 0.0;
}

// Potholes: in each 10 m of each 3.5 m lane one with probability per_km / 100, 0.3-1 m
// across and 2-6 cm deep (a flat bottom, edges sloping over the outer 30 % of the radius).
double potholeOffset(const StreetPlace& s, double per_km, std::uint64_t seed) {
    if (per_km <= 0.0) return 0.0;
    const double lane_w = 3.5, cell = 10.0;
    const double ia = std::floor(s.along / cell), ic = std::floor(s.across / lane_w);
    const std::uint64_t h = hash64(seed ^ s.street(), std::uint64_t(std::int64_t(ia)),
                                   std::uint64_t(std::int64_t(ic)));
    if (hashUniform(h) >= per_km * cell / 1000.0) return 0.0;
    const double radius = 0.15 + 0.35 * hashUniform(hash64(h, 1));
    const double depth = 0.02 + 0.04 * hashUniform(hash64(h, 2));
    const double ca = (ia + 0.1 + 0.8 * hashUniform(hash64(h, 3))) * cell;
    const double cc = (ic + 0.2 + 0.6 * hashUniform(hash64(h, 4))) * lane_w;
    const double r = std::hypot(s.along - ca, s.across - cc);
    return r < radius ? -depth * std::min(1.0, (1.0 - r / radius) / 0.3) : 0.0;
}

}  // namespace

double City::roadCamber(double x, double y) const {
    const StreetPlace s = streetPlace(x, y, config);
    return s.road ? config.camber * (config.carriageway / 2.0 - std::abs(s.across)) : 0.0;
}

double City::groundHeight(double x, double y) const {
    const double k = 2.0 * kPi / config.hill_wavelength, A = config.hill_amplitude;
    return A * (0.6 * std::sin(k * x + hill_phase[0]) * std::sin(0.77 * k * y + hill_phase[1]) +
                0.4 * std::sin(0.53 * k * (x + y) + hill_phase[2])) +
           0.5 * config.ramp_height * (1.0 + std::tanh((x - ramp_x) / rampWidth(config))) +
           roadCamber(x, y);
}

Eigen::Vector3d City::groundNormal(double x, double y) const {
    const double k = 2.0 * kPi / config.hill_wavelength, A = config.hill_amplitude;
    const double th = std::tanh((x - ramp_x) / rampWidth(config));
    double dx = A * (0.6 * k * std::cos(k * x + hill_phase[0]) * std::sin(0.77 * k * y + hill_phase[1]) +
                     0.4 * 0.53 * k * std::cos(0.53 * k * (x + y) + hill_phase[2])) +
                0.5 * config.ramp_height * (1.0 - th * th) / rampWidth(config);
    double dy = A * (0.6 * 0.77 * k * std::sin(k * x + hill_phase[0]) * std::cos(0.77 * k * y + hill_phase[1]) +
                     0.4 * 0.53 * k * std::cos(0.53 * k * (x + y) + hill_phase[2]));
    // The camber falls away from the nearer centre line (roadCamber).
    const StreetPlace s = streetPlace(x, y, config);
    if (s.road) (s.axis == 0 ? dy : dx) -= config.camber * (s.across < 0 ? -1.0 : 1.0);
    return Eigen::Vector3d(-dx, -dy, 1.0).normalized();
}

double City::groundRoughness(double x, double y) const {
    const StreetPlace s = streetPlace(x, y, config);
    if (!s.road) return 0.03 * valueNoise(x, y, 1.0, roughness_seed + 2);
    return 0.01 * valueNoise(x, y, 1.0, roughness_seed) + 0.02 * valueNoise(x, y, 5.0, roughness_seed + 1) +
           manholeOffset(s, config.manhole_spacing, roughness_seed + 3) +
           potholeOffset(s, config.potholes_per_km, roughness_seed + 4);
}

std::vector<double> City::groundMeshLines(double ext, double cell) const {
    // A regular grid with the camber's creases added (each street's centre line and kerbs),
    // so that the mesh is exact across the carriageway; regular lines that would leave a
    // sliver beside a crease are dropped.
    const double pitch = gridPitch(config), half = config.carriageway / 2.0;
    std::vector<double> creases;
    for (int k = int(std::floor(-ext / pitch)); k <= int(std::ceil(ext / pitch)); ++k)
        for (double v : {k * pitch - half, k * pitch, k * pitch + half})
            if (std::abs(v) < ext) creases.push_back(v);
    std::vector<double> lines = creases;
    const int n = int(std::ceil(2.0 * ext / cell));
    for (int i = 0; i <= n; ++i) {
        const double v = -ext + i * cell;
        if (std::none_of(creases.begin(), creases.end(), [&](double c) { return std::abs(c - v) < 0.5; }))
            lines.push_back(v);
    }
    std::sort(lines.begin(), lines.end());
    return lines;
}

}  // namespace ndtslam::sim
