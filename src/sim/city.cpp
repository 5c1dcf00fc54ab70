#include "ndtslam/sim/city.hpp"

#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::sim {

// ---------------------------------------------------------------- random numbers
std::uint64_t hash64(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
    std::uint64_t z = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull) * 0xBF58476D1CE4E5B9ull ^
                      (c + 0x85EBCA77C2B2AE63ull) * 0x94D049BB133111EBull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double hashUniform(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

Rng::Rng(std::uint64_t seed) {
    for (int i = 0; i < 4; ++i) state_[i] = hash64(seed, std::uint64_t(i) + 1);
}

// xoshiro256** (Blackman and Vigna): small, fast, and fully specified here.
std::uint64_t Rng::next() {
    auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
}

double Rng::uniform(double a, double b) { return a + (b - a) * hashUniform(next()); }

double Rng::normal(double mean, double sd) {
    // Box-Muller; 1 - u keeps the logarithm finite.
    const double u = 1.0 - uniform(), v = uniform();
    return mean + sd * std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * kPi * v);
}

int Rng::integer(int lo, int hi) {
    return std::min(hi, lo + int(std::floor(uniform() * double(hi - lo + 1))));
}

// ---------------------------------------------------------------- presets
std::string toString(Urbanization u) {
    switch (u) {
        case Urbanization::Sparse: return "sparse";
        case Urbanization::Suburban: return "suburban";
        default: return "dense";
    }
}

// The three street types of the paper's Figure 4, from what such streets are like, not from
// the errors they produce: open roads with low-rise houses and trees (sparse), mid-rise blocks
// (sub-urban), and 60-200 m towers along narrow streets as in Tsim Sha Tsui (dense).
// Window-to-wall ratios: about 23 % for houses (window_share 0.5), 31 % for mid-rise flats
// (0.65), 47 % for commercial towers with ribbon glazing (1.0), as building-stock surveys
// give them (residential 20-30 %, offices 40-60 %).
CityConfig cityPreset(Urbanization level) {
    CityConfig c;
    c.level = level;
    switch (level) {
        case Urbanization::Sparse:
            c.block = 110, c.carriageway = 14, c.sidewalk = 6;
            c.lot_min = 20, c.lot_max = 40, c.depth_min = 10, c.depth_max = 18;
            c.height_min = 4, c.height_max = 12, c.setback_min = 8, c.setback_max = 25;
            c.empty_lot = 0.55, c.tree_spacing = 12, c.open_land_trees = 0.6;
            c.light_spacing = 40, c.hill_amplitude = 4, c.hill_wavelength = 600;
            c.parking_occupancy = 0.5, c.hedge_share = 0.5, c.facade_units = 0.1;
            c.garden_shrubs = 1.0, c.gantries = 0.03, c.window_share = 0.5;
            c.garden_fences = 0.3, c.bicycles = 0.5;
            break;
        case Urbanization::Suburban:
            c.block = 70, c.carriageway = 14, c.sidewalk = 4;
            c.lot_min = 15, c.lot_max = 30, c.depth_min = 12, c.depth_max = 25;
            c.height_min = 12, c.height_max = 40, c.setback_min = 2, c.setback_max = 6;
            c.empty_lot = 0.2, c.tree_spacing = 20, c.open_land_trees = 0.2;
            c.light_spacing = 30, c.hill_amplitude = 3, c.hill_wavelength = 500;
            c.parking_occupancy = 0.3, c.hedge_share = 0.2, c.facade_units = 0.3;
            c.garden_shrubs = 0.5, c.shop_signs = 0.2, c.railings = 0.3;
            c.footbridges = 0.05, c.gantries = 0.05, c.window_share = 0.65;
            c.garden_fences = 0.2, c.bicycles = 1.0;
            break;
        case Urbanization::Dense:
            c.block = 50, c.carriageway = 14, c.sidewalk = 3;
            c.lot_min = 15, c.lot_max = 25, c.depth_min = 15, c.depth_max = 22;
            c.height_min = 60, c.height_max = 200, c.setback_min = 0, c.setback_max = 1;
            c.empty_lot = 0.05, c.tree_spacing = 0, c.open_land_trees = 0;
            c.light_spacing = 25, c.hill_amplitude = 2, c.hill_wavelength = 400;
            c.parking_occupancy = 0.0, c.hedge_share = 0.0, c.facade_units = 0.5;
            c.garden_shrubs = 0.0, c.shop_signs = 0.5, c.railings = 1.0;
            c.footbridges = 0.15, c.gantries = 0.1, c.window_share = 1.0;
            break;
    }
    return c;
}

// From German street design (RASt 06, residential streets): 5.5-7 m lanes plus 2 m parking
// lanes, 2.5 m footways; detached and semi-detached houses of 2-3 storeys on 12-20 m plots,
// set back 3-8 m behind front gardens; kerbside parking 70 % taken, as residential streets
// are in the evening and on weekends.
CityConfig residentialStreetPreset() {
    CityConfig c = cityPreset(Urbanization::Sparse);
    c.block = 80, c.carriageway = 11, c.sidewalk = 4.5;
    c.lot_min = 12, c.lot_max = 20, c.depth_min = 10, c.depth_max = 14;
    c.height_min = 7, c.height_max = 13, c.setback_min = 3, c.setback_max = 8;
    c.empty_lot = 0.15, c.tree_spacing = 12, c.open_land_trees = 0.5;
    c.light_spacing = 30, c.hill_amplitude = 2, c.hill_wavelength = 600;
    c.parking_occupancy = 0.7, c.hedge_share = 0.6, c.facade_units = 0.05;
    c.garden_shrubs = 2.0, c.gantries = 0.0, c.window_share = 0.5;
    c.garden_fences = 0.5, c.bicycles = 2.0;
    return c;
}

// ---------------------------------------------------------------- meshes
void Mesh::addBox(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double yaw) {
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
    const Eigen::Vector3d h = 0.5 * size;
    std::vector<Eigen::Vector2d> ring;
    for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
        ring.push_back(c.head<2>() + R * Eigen::Vector2d(sx * h.x(), sy * h.y()));
    addPrism(ring, c.z() - h.z(), c.z() + h.z());
}

void Mesh::addPrism(const std::vector<Eigen::Vector2d>& ring, double z0, double z1) {
    const int base = int(vertices.size()), n = int(ring.size());
    for (const auto& p : ring) vertices.emplace_back(float(p.x()), float(p.y()), float(z0));
    for (const auto& p : ring) vertices.emplace_back(float(p.x()), float(p.y()), float(z1));
    for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        triangles.emplace_back(base + i, base + j, base + n + j);
        triangles.emplace_back(base + i, base + n + j, base + n + i);
    }
    for (int i = 1; i + 1 < n; ++i) {  // caps as fans: footprints here are convex
        triangles.emplace_back(base, base + i + 1, base + i);
        triangles.emplace_back(base + n, base + n + i, base + n + i + 1);
    }
}

void Mesh::addRod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double thickness) {
    const Eigen::Vector3d u = (b - a).normalized();
    const Eigen::Vector3d v = (std::abs(u.z()) < 0.9 ? u.cross(Eigen::Vector3d::UnitZ())
                                                      : u.cross(Eigen::Vector3d::UnitX())).normalized();
    const Eigen::Vector3d w = u.cross(v), hv = 0.5 * thickness * v, hw = 0.5 * thickness * w;
    const int base = int(vertices.size());
    for (const Eigen::Vector3d& end : {a, b})
        for (const Eigen::Vector3d& c : {Eigen::Vector3d(-hv - hw), Eigen::Vector3d(hv - hw),
                                         Eigen::Vector3d(hv + hw), Eigen::Vector3d(-hv + hw)})
            vertices.push_back((end + c).cast<float>());
    for (int i = 0; i < 4; ++i) {  // four sides, then the two ends
        const int j = (i + 1) % 4;
        triangles.emplace_back(base + i, base + j, base + 4 + j);
        triangles.emplace_back(base + i, base + 4 + j, base + 4 + i);
    }
    triangles.emplace_back(base, base + 2, base + 1);
    triangles.emplace_back(base, base + 3, base + 2);
    triangles.emplace_back(base + 4, base + 5, base + 6);
    triangles.emplace_back(base + 4, base + 6, base + 7);
}

void Mesh::addBicycle(const Eigen::Vector3d& base, double heading) {
    const Eigen::Vector3d f(std::cos(heading), std::sin(heading), 0.0), up = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d side = up.cross(f);
    const double r = 0.34;
    const Eigen::Vector3d rear = base - 0.525 * f + r * up, front = base + 0.525 * f + r * up;
    for (const Eigen::Vector3d& hub : {rear, front})
        for (int k = 0; k < 12; ++k) {  // the rim in 12 pieces
            const double t0 = 2.0 * kPi * k / 12, t1 = 2.0 * kPi * (k + 1) / 12;
            addRod(hub + r * (std::cos(t0) * f + std::sin(t0) * up),
                   hub + r * (std::cos(t1) * f + std::sin(t1) * up), 0.035);
        }
    const Eigen::Vector3d crank = base + 0.3 * up - 0.05 * f, seat = crank + 0.55 * up - 0.12 * f,
                          head = front + 0.45 * up - 0.12 * f;
    for (const auto& [a, b] : {std::pair{rear, crank}, {rear, seat}, {crank, seat}, {crank, head},
                               {seat, head}, {head, front}})
        addRod(a, b, 0.035);
    addRod(head - 0.3 * side + 0.1 * up, head + 0.3 * side + 0.1 * up, 0.03);  // handlebar
    addBox(seat + 0.06 * up, {0.26, 0.14, 0.06}, heading);                     // saddle
}

void Mesh::addCar(const Eigen::Vector3d& base, double yaw, double L, double W, double H) {
    const Eigen::Vector3d cabin =
        base + Eigen::Vector3d(-0.1 * L * std::cos(yaw), -0.1 * L * std::sin(yaw), 0.0);
    addBox(base + Eigen::Vector3d(0, 0, 0.6), {L, W, 0.7}, yaw);
    addBox(cabin + Eigen::Vector3d(0, 0, 0.95 + (H - 0.95) / 2), {0.55 * L, W - 0.15, H - 0.95}, yaw);
}

void Mesh::addFoliage(const Eigen::Vector3d& c, const Eigen::Vector3d& radii, double free_path,
                      double leaf, std::uint64_t seed) {
    const double volume = 4.0 / 3.0 * kPi * radii.prod();
    const double leaf_area = 0.75 * std::sqrt(3.0) * leaf * leaf;
    const int leaves = int(std::lround(volume * 2.0 / (free_path * leaf_area)));
    Rng rng(seed);
    for (int k = 0; k < leaves; ++k) {
        Eigen::Vector3d u;
        do u = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        while (u.squaredNorm() > 1.0);
        const Eigen::Vector3d p = c + radii.cwiseProduct(u);
        Eigen::Vector3d n(rng.normal(), rng.normal(), rng.normal());
        n = n.norm() > 1e-9 ? n.normalized() : Eigen::Vector3d::UnitZ();
        const Eigen::Vector3d t1 = n.unitOrthogonal(), t2 = n.cross(t1);
        const int b = int(vertices.size());
        for (int v = 0; v < 3; ++v) {
            const double a = 2.0 * kPi * v / 3.0;
            vertices.push_back((p + leaf * (std::cos(a) * t1 + std::sin(a) * t2)).cast<float>());
        }
        triangles.emplace_back(b, b + 1, b + 2);
    }
}

void Mesh::append(const Mesh& o) {
    const int base = int(vertices.size());
    vertices.insert(vertices.end(), o.vertices.begin(), o.vertices.end());
    for (const auto& t : o.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

// ---------------------------------------------------------------- path
Eigen::Vector2d Path::at(double s, double lateral, double* h) const {
    if (xy.size() < 2) throw Error("sim path", "has fewer than two samples");
    const double u = std::clamp(s / step, 0.0, double(xy.size() - 1));
    const std::size_t i = std::min(std::size_t(u), xy.size() - 2), j = i + 1;
    const double f = u - double(i);
    double dh = heading[j] - heading[i];
    dh = std::atan2(std::sin(dh), std::cos(dh));
    const double hd = heading[i] + f * dh;
    if (h) *h = hd;
    const Eigen::Vector2d p = (1.0 - f) * xy[i] + f * xy[j];
    return p + lateral * Eigen::Vector2d(-std::sin(hd), std::cos(hd));
}

double Path::curvatureAt(double s) const {
    const double u = std::clamp(s / step, 0.0, double(curvature.size() - 1));
    return curvature[std::size_t(std::lround(u))];
}

bool City::onPane(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const {
    if (config.window_share <= 0.0 || std::abs(n.z()) > 0.2 * n.norm()) return false;  // roofs
    // The grid's walls face along x or y: the coordinate along the wall is the other one.
    const double along = std::abs(n.x()) > std::abs(n.y()) ? p.y() : p.x();
    const double bay = along - 3.0 * std::floor(along / 3.0);
    const double height = p.z() - groundHeight(p.x(), p.y());
    const double in_floor = height - 3.0 * std::floor(height / 3.0);
    return height > 0.0 && in_floor >= 0.9 && in_floor < 2.3 && std::abs(bay - 1.5) < 1.5 * config.window_share;
}

}  // namespace ndtslam::sim
