// The generated city: the route, the blocks with their buildings, the street furniture and
// the ground mesh, from one seed.
#include <algorithm>
#include <cmath>

#include "city_texture.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/sim/city.hpp"

namespace ndtslam::sim {

namespace {

// Dense polyline of the grid route with 90-degree corners rounded by arcs of radius r.
Path buildPath(const std::vector<Eigen::Vector2d>& nodes, double r, double step) {
    std::vector<Eigen::Vector2d> fine;
    const double ds = 0.05;
    auto line = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        const double len = (b - a).norm();
        const int n = std::max(1, int(std::ceil(len / ds)));
        for (int k = fine.empty() ? 0 : 1; k <= n; ++k)
            fine.push_back(a + (b - a) * (double(k) / n));
    };
    Eigen::Vector2d cur = nodes.front();
    for (std::size_t i = 1; i + 1 < nodes.size(); ++i) {
        const Eigen::Vector2d din = (nodes[i] - nodes[i - 1]).normalized();
        const Eigen::Vector2d dout = (nodes[i + 1] - nodes[i]).normalized();
        const double cross = din.x() * dout.y() - din.y() * dout.x();
        if (std::abs(cross) < 1e-9) continue;  // straight through
        const Eigen::Vector2d a = nodes[i] - r * din, b = nodes[i] + r * dout;
        line(cur, a);
        // Arc from a to b: centre at a + r * left-normal (left turn) or right-normal.
        const Eigen::Vector2d nrm =
            cross > 0 ? Eigen::Vector2d(-din.y(), din.x()) : Eigen::Vector2d(din.y(), -din.x());
        const Eigen::Vector2d c = a + r * nrm;
        const double a0 = std::atan2(a.y() - c.y(), a.x() - c.x());
        const double sweep = (cross > 0 ? 1.0 : -1.0) * kPi / 2.0;
        const int n = int(std::ceil(r * kPi / 2.0 / ds));
        for (int k = 1; k <= n; ++k) {
            const double ang = a0 + sweep * double(k) / n;
            fine.push_back(c + r * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
        }
        cur = b;
    }
    line(cur, nodes.back());
    // Resample at `step` by arc length.
    Path p;
    p.step = step;
    std::vector<double> cum(fine.size(), 0.0);
    for (std::size_t i = 1; i < fine.size(); ++i)
        cum[i] = cum[i - 1] + (fine[i] - fine[i - 1]).norm();
    std::size_t j = 0;
    for (double s = 0.0; s <= cum.back(); s += step) {
        while (j + 2 < fine.size() && cum[j + 1] < s) ++j;
        const double f = (s - cum[j]) / std::max(1e-12, cum[j + 1] - cum[j]);
        p.xy.push_back(fine[j] + std::clamp(f, 0.0, 1.0) * (fine[j + 1] - fine[j]));
    }
    const std::size_t n = p.xy.size();
    p.heading.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d d = p.xy[std::min(i + 1, n - 1)] - p.xy[i > 0 ? i - 1 : 0];
        p.heading[i] = std::atan2(d.y(), d.x());
    }
    p.curvature.assign(n, 0.0);
    for (std::size_t i = 1; i + 1 < n; ++i) {
        double dh = p.heading[i + 1] - p.heading[i - 1];
        dh = std::atan2(std::sin(dh), std::cos(dh));
        p.curvature[i] = dh / (2.0 * step);
    }
    return p;
}

}  // namespace

namespace {

// The city grows in a fixed order from one random stream (route, stops, then block by block
// the lots and the street furniture), so that a seed gives the same city every time.
class CityBuilder {
  public:
    CityBuilder(City& city, const CityConfig& cfg, std::uint64_t seed)
        : city_(city),
          cfg_(cfg),
          rng_(seed),
          hw_(cfg.carriageway / 2.0 + cfg.sidewalk),
          pitch_(cfg.block + 2.0 * hw_),
          radius_(cfg.grid_radius),
          cap_(std::min(cfg.depth_max, cfg.block * 0.45)) {}

    void hills() {
        for (int i = 0; i < 4; ++i) city_.hill_phase[i] = rng_.uniform(0.0, 2.0 * kPi);
    }
    std::vector<Eigen::Vector2d> route(double route_length);
    void ramp();
    void stops(const std::vector<Eigen::Vector2d>& nodes);
    void blocks();
    void groundMesh();

  private:
    void lots(const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
              const Eigen::Vector2d& inward, double from, double to);
    void building(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& inward,
                  double depth, double height);
    void tree(const Eigen::Vector2d& p, double min_height, double max_height, double min_crown,
              double max_crown, double trunk);
    void streetside(const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                    const Eigen::Vector2d& inward, double len);

    City& city_;
    const CityConfig& cfg_;
    Rng rng_;
    double hw_;     // street centre line to block edge
    double pitch_;  // grid pitch
    int radius_;
    double cap_;  // deepest building
};

// Random turns at intersections, no U-turns, staying one block inside the grid.
std::vector<Eigen::Vector2d> CityBuilder::route(double route_length) {
    std::vector<Eigen::Vector2d> nodes{Eigen::Vector2d(0, 0)};
    int ix = 0, iy = 0, dir = 0;  // 0 east, 1 north, 2 west, 3 south
    const int DX[4] = {1, 0, -1, 0}, DY[4] = {0, 1, 0, -1};
    double length = 0.0;
    int straight_run = 0;
    while (length < route_length + 2.0 * pitch_) {
        std::vector<std::pair<int, double>> options;  // direction, weight
        for (const auto& [d, w] :
             {std::pair{dir, 0.5}, {(dir + 1) % 4, 0.25}, {(dir + 3) % 4, 0.25}}) {
            const int nx = ix + DX[d], ny = iy + DY[d];
            if (std::abs(nx) <= radius_ - 1 && std::abs(ny) <= radius_ - 1)
                options.push_back({d, d == dir && straight_run >= 3 ? 0.1 : w});
        }
        if (options.empty())
            options.push_back({(dir + 1) % 4, 1.0});  // cannot happen inside the grid
        double total = 0.0;
        for (const auto& o : options) total += o.second;
        double u = rng_.uniform(0.0, total);
        int next = options.back().first;
        for (const auto& o : options) {
            if (u < o.second) {
                next = o.first;
                break;
            }
            u -= o.second;
        }
        straight_run = next == dir ? straight_run + 1 : 0;
        dir = next, ix += DX[dir], iy += DY[dir];
        nodes.emplace_back(ix * pitch_, iy * pitch_);
        length += pitch_;
    }
    city_.route = buildPath(nodes, std::min(9.0, hw_), 0.5);
    return nodes;
}

// The ramp (north-south) where the route first runs east or west 100 m after its start, so
// that even the shortest drive climbs it.
void CityBuilder::ramp() {
    const Path& r = city_.route;
    for (std::size_t i = std::size_t(100.0 / r.step); i < r.xy.size(); ++i) {
        const double c = std::cos(r.heading[i]);
        if (std::abs(c) > 0.999) {
            city_.ramp_x = r.xy[i].x() + (c > 0 ? 1.0 : -1.0) * 0.6 * cfg_.ramp_length;
            return;
        }
    }
}

// Traffic-light stops before some intersections (the stop line is at the block edge).
void CityBuilder::stops(const std::vector<Eigen::Vector2d>& nodes) {
    const Path& r = city_.route;
    std::size_t last = 0;
    for (std::size_t i = 1; i + 1 < nodes.size(); ++i) {
        // The path passes each intersection once in order: nearest sample after the last one.
        const std::size_t stop = std::min(r.xy.size(), last + std::size_t(2.0 * pitch_ / r.step));
        std::size_t best = last;
        for (std::size_t m = last; m < stop; ++m)
            if ((r.xy[m] - nodes[i]).squaredNorm() < (r.xy[best] - nodes[i]).squaredNorm())
                best = m;
        last = best;
        const double s_line = double(best) * r.step - hw_ - 2.0;
        if (rng_.chance(0.25) && s_line > 90.0) city_.stop_s.push_back(s_line);
    }
}

void CityBuilder::building(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                           const Eigen::Vector2d& inward, double depth, double height) {
    urban::Building bd;
    std::vector<Eigen::Vector2d> ring = {a, b, b + inward * depth, a + inward * depth};
    // Counter-clockwise for outward-facing walls.
    const Eigen::Vector2d e1 = ring[1] - ring[0], e2 = ring[2] - ring[1];
    if (e1.x() * e2.y() - e1.y() * e2.x() < 0) std::reverse(ring.begin(), ring.end());
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double zmin = 1e9;
    for (const auto& p : ring)
        c += p / 4.0, zmin = std::min(zmin, city_.groundHeight(p.x(), p.y()));
    bd.top = city_.groundHeight(c.x(), c.y()) + height;
    bd.id = "b" + std::to_string(city_.buildings.size());
    bd.rings.push_back(ring);
    const std::size_t first = city_.structures.triangles.size();
    city_.structures.addPrism(ring, zmin - 1.0, bd.top);
    city_.building_faces.resize(first, 0);
    city_.building_faces.resize(city_.structures.triangles.size(), 1);
    city_.buildings.push_back(std::move(bd));
    addFacadeUnits(city_, a, b, inward, height);
    addShopSigns(city_, a, b, inward, height);
}

// A trunk and a crown of foliage (height, then crown radius, drawn in that order).
void CityBuilder::tree(const Eigen::Vector2d& p, double min_height, double max_height,
                       double min_crown, double max_crown, double trunk) {
    const double z = city_.groundHeight(p.x(), p.y());
    const double hgt = rng_.uniform(min_height, max_height),
                 cr = rng_.uniform(min_crown, max_crown);
    city_.props.addBox(Eigen::Vector3d(p.x(), p.y(), z + hgt / 2 - 0.5), {trunk, trunk, hgt + 1.0});
    // The crown's leaves come from the tree's own stream, so the city's stays as it was.
    city_.props.addFoliage(Eigen::Vector3d(p.x(), p.y(), z + hgt + cr * 0.6),
                           Eigen::Vector3d(cr, cr, cr * 0.9), 0.8, 0.3, positionHash(p, 0x7EE));
}

// Lots along one block edge: a building, or an empty lot (with trees on open land).
void CityBuilder::lots(const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                       const Eigen::Vector2d& inward, double from, double to) {
    double s = from;
    while (s < to - cfg_.lot_min * 0.5) {
        const double frontage = std::min(rng_.uniform(cfg_.lot_min, cfg_.lot_max), to - s);
        const bool empty = rng_.chance(cfg_.empty_lot);
        const double setback = rng_.uniform(cfg_.setback_min, cfg_.setback_max);
        const double depth = std::min(rng_.uniform(cfg_.depth_min, cfg_.depth_max), cap_);
        const double gap = rng_.uniform(0.0, cfg_.level == Urbanization::Dense ? 0.5 : 3.0);
        const double u = rng_.uniform();
        const double height = cfg_.height_min * std::pow(cfg_.height_max / cfg_.height_min, u);
        // A hedge at the front of a lot with room for one; drawn apart from the city's stream.
        const Eigen::Vector2d front = origin + along * s;
        if (empty || setback > 2.0) {
            const double u_front = hashUniform(positionHash(front, 0x4ED6E));
            const Eigen::Vector2d a = front + along * 0.5, b = front + along * (frontage - 0.5);
            if (u_front < cfg_.hedge_share)
                addHedge(city_, a, b, inward, 0.3);
            else if (u_front < cfg_.hedge_share + (1.0 - cfg_.hedge_share) * cfg_.garden_fences)
                addGardenFence(city_, a, b, inward, 0.2);
        }
        addGardenShrubs(city_, front, along, inward, frontage, empty ? cap_ : setback);
        if (!empty && frontage - gap > 4.0) {
            building(origin + along * (s + gap / 2) + inward * setback,
                     origin + along * (s + frontage - gap / 2) + inward * setback, inward, depth,
                     height);
        } else if (empty && cfg_.open_land_trees > 0.0) {
            const int trees = int(std::round(cfg_.open_land_trees * frontage * cap_ / 1000.0));
            for (int k = 0; k < trees; ++k) {
                const Eigen::Vector2d p = origin + along * rng_.uniform(s + 2, s + frontage - 2) +
                                          inward * rng_.uniform(4.0, cap_ + 4.0);
                tree(p, 3.0, 6.0, 1.5, 3.0, 0.35);
            }
        }
        s += frontage;
    }
}

// Kerb, street lights, signs now and then and trees along one block edge's sidewalk.
void CityBuilder::streetside(const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                             const Eigen::Vector2d& inward, double len) {
    // Kerb: 0.15 m above the road, in 5 m pieces that follow the ground.
    const Eigen::Vector2d kerb_line = origin - inward * (cfg_.sidewalk - 0.15);
    const double yaw = std::atan2(along.y(), along.x());
    for (double s = -cfg_.sidewalk; s < len + cfg_.sidewalk - 1e-6; s += 5.0) {
        const double l = std::min(5.0, len + cfg_.sidewalk - s);
        const Eigen::Vector2d p = kerb_line + along * (s + l / 2);
        city_.props.addBox(Eigen::Vector3d(p.x(), p.y(), city_.groundHeight(p.x(), p.y()) - 0.075),
                           {l, 0.3, 0.45}, yaw);
    }
    const Eigen::Vector2d pole_line = origin - inward * (cfg_.sidewalk - 0.6);
    std::vector<double> poles;
    for (double s = rng_.uniform(2.0, cfg_.light_spacing); s < len - 2.0; s += cfg_.light_spacing) {
        poles.insert(poles.end(), {s, s + cfg_.light_spacing / 2});
        const Eigen::Vector2d p = pole_line + along * s;
        const double z = city_.groundHeight(p.x(), p.y());
        city_.props.addBox(Eigen::Vector3d(p.x(), p.y(), z + 3.75), {0.22, 0.22, 8.5});
        const Eigen::Vector2d arm = p - inward * 0.9;
        city_.props.addBox(Eigen::Vector3d(arm.x(), arm.y(), z + 7.8), {0.25, 0.25, 0.25}, yaw);
        if (rng_.chance(0.35)) {
            const Eigen::Vector2d q = pole_line + along * (s + cfg_.light_spacing / 2);
            const double zq = city_.groundHeight(q.x(), q.y());
            city_.props.addBox(Eigen::Vector3d(q.x(), q.y(), zq + 1.1), {0.08, 0.08, 2.6});
            city_.props.addBox(Eigen::Vector3d(q.x(), q.y(), zq + 2.5), {0.7, 0.05, 0.6}, yaw);
        }
    }
    addParkedCars(city_, origin, along, inward, len, cfg_.sidewalk - 1.2, poles);
    addRailing(city_, origin, along, inward, len, cfg_.sidewalk - 0.45);
    addBicycles(city_, origin, along, inward, len);
    // One chance a street segment: from the blocks' south and west edges only.
    if (inward.x() > 0.5 || inward.y() > 0.5) addCrossing(city_, origin, along, inward, len, hw_);
    if (cfg_.tree_spacing <= 0.0) return;
    const Eigen::Vector2d tree_line = origin - inward * 1.2;
    for (double s = rng_.uniform(3.0, cfg_.tree_spacing); s < len - 3.0;
         s += cfg_.tree_spacing * rng_.uniform(0.8, 1.2))
        tree(tree_line + along * s, 2.5, 4.5, 1.2, 2.5, 0.3);
}

void CityBuilder::blocks() {
    for (int bx = -radius_; bx < radius_; ++bx)
        for (int by = -radius_; by < radius_; ++by) {
            const double x0 = bx * pitch_ + hw_, y0 = by * pitch_ + hw_, x1 = x0 + cfg_.block,
                         y1 = y0 + cfg_.block;
            const double side0 = cap_ + cfg_.setback_max, B = cfg_.block;
            lots({x0, y0}, {1, 0}, {0, 1}, 0.0, B);             // south edge
            lots({x1, y1}, {-1, 0}, {0, -1}, 0.0, B);           // north edge
            lots({x1, y0}, {0, 1}, {-1, 0}, side0, B - side0);  // east edge
            lots({x0, y1}, {0, -1}, {1, 0}, side0, B - side0);  // west edge
            streetside({x0, y0}, {1, 0}, {0, 1}, B);
            streetside({x1, y1}, {-1, 0}, {0, -1}, B);
            streetside({x1, y0}, {0, 1}, {-1, 0}, B);
            streetside({x0, y1}, {0, -1}, {1, 0}, B);
        }
}

// A triangle grid about 4 m apart following the hills (chord error below 2 mm) with lines on
// the camber's creases; each cell is split along the diagonal that follows the ground (in an
// intersection, the crease between its two streets' cambers).
void CityBuilder::groundMesh() {
    const double ext = radius_ * pitch_ + 20.0;
    const std::vector<double> lines = city_.groundMeshLines(ext, 4.0);
    const int n = int(lines.size()) - 1;
    city_.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(-ext, -ext), Eigen::Vector2d(ext, ext));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = lines[std::size_t(i)], y = lines[std::size_t(j)];
            city_.ground.vertices.emplace_back(float(x), float(y), float(city_.groundHeight(x, y)));
        }
    const auto z = [&](int v) { return double(city_.ground.vertices[std::size_t(v)].z()); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            const double xm = 0.5 * (lines[std::size_t(i)] + lines[std::size_t(i) + 1]),
                         ym = 0.5 * (lines[std::size_t(j)] + lines[std::size_t(j) + 1]);
            const double mid = city_.groundHeight(xm, ym);
            if (std::abs(0.5 * (z(a) + z(d)) - mid) <= std::abs(0.5 * (z(b) + z(c)) - mid)) {
                city_.ground.triangles.emplace_back(a, b, d);
                city_.ground.triangles.emplace_back(a, d, c);
            } else {
                city_.ground.triangles.emplace_back(a, b, c);
                city_.ground.triangles.emplace_back(b, d, c);
            }
        }
}

}  // namespace

City generateCity(const CityConfig& cfg, std::uint64_t seed, double route_length) {
    if (!(cfg.block > 10.0) || !(cfg.carriageway > 0.0) || cfg.grid_radius < 2)
        throw Error("sim city",
                    "block must exceed 10 m, carriageway be positive, grid_radius >= 2");
    City city;
    city.config = cfg;
    city.roughness_seed = hash64(seed, 0x2006);
    CityBuilder builder(city, city.config, seed);
    builder.hills();
    const std::vector<Eigen::Vector2d> nodes = builder.route(route_length);
    builder.ramp();
    builder.stops(nodes);
    builder.blocks();
    builder.groundMesh();
    city.building_faces.resize(city.structures.triangles.size(), 0);
    city.ground.reflectivity = 0.12f;
    city.structures.reflectivity = 0.35f;
    city.props.reflectivity = 0.5f;
    return city;
}

}  // namespace ndtslam::sim
