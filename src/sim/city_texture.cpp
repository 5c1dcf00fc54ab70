#include "city_texture.hpp"

#include <algorithm>
#include <cmath>

#include "ndtslam/core/se3.hpp"

namespace ndtslam::sim {

std::uint64_t positionHash(const Eigen::Vector2d& p, std::uint64_t what) {
    return hash64(std::uint64_t(std::llround(p.x() * 100.0)),
                  std::uint64_t(std::llround(p.y() * 100.0)), what);
}

namespace {

// A stream of its own for each piece of texture, from where it is.
Rng localRng(const Eigen::Vector2d& p, std::uint64_t what) { return Rng(positionHash(p, what)); }

}  // namespace

void addParkedCars(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                   const Eigen::Vector2d& inward, double length, double kerb_offset,
                   const std::vector<double>& poles) {
    const double occupancy = city.config.parking_occupancy;
    if (occupancy <= 0.0) return;
    Rng rng = localRng(origin + along, 0xCA25);
    const double yaw = std::atan2(along.y(), along.x());
    for (double s = 8.0; s + 6.0 < length - 8.0; s += 6.0) {  // not across an intersection
        const bool parked = rng.chance(occupancy);
        const double length_m = rng.uniform(4.0, 4.9), width = rng.uniform(1.7, 1.9),
                     height = rng.uniform(1.4, 1.7), jitter = rng.uniform(-0.4, 0.4);
        if (!parked) continue;
        const double mid = s + 3.0 + jitter;
        if (std::any_of(poles.begin(), poles.end(),
                        [&](double q) { return std::abs(q - mid) < length_m / 2 + 1.0; }))
            continue;
        const Eigen::Vector2d p = origin + along * mid - inward * kerb_offset;
        const double facing = rng.chance(0.5) ? yaw : yaw + 3.141592653589793;
        city.parked_cars.push_back(p);
        city.props.addCar({p.x(), p.y(), city.groundHeight(p.x(), p.y())}, facing, length_m, width,
                          height);
    }
}

void addHedge(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
              const Eigen::Vector2d& inward, double inset) {
    Rng rng = localRng(a, 0x4ED6E);
    const double length = (b - a).norm(), height = rng.uniform(1.0, 1.8);
    if (length < 2.0) return;
    const Eigen::Vector2d dir = (b - a) / length;
    // Overlapping ellipsoids every 1.5 m: a dense bush (mean free path 0.4 m).
    for (double s = 0.75; s < length - 0.5; s += 1.5) {
        const Eigen::Vector2d p = a + dir * s + inward * (inset + 0.5);
        const double z = city.groundHeight(p.x(), p.y());
        const Eigen::Vector3d radii(std::abs(dir.x()) * 1.0 + std::abs(dir.y()) * 0.5,
                                    std::abs(dir.y()) * 1.0 + std::abs(dir.x()) * 0.5, height / 2);
        city.props.addFoliage({p.x(), p.y(), z + height / 2}, radii, 0.4, 0.3,
                              hash64(std::uint64_t(s * 100.0), rng.integer(0, 1 << 30), 0x4ED6E));
    }
}

void addGardenFence(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& inward, double inset) {
    Rng rng = localRng(a, 0xFE2CE);
    const double length = (b - a).norm(), height = rng.uniform(0.8, 1.2);
    if (length < 2.0) return;
    const Eigen::Vector2d dir = (b - a) / length;
    const double yaw = std::atan2(dir.y(), dir.x());
    const Eigen::Vector2d line = a + inward * inset;
    for (double s = 0.0; s <= length + 1e-6; s += length / std::ceil(length / 2.5)) {  // posts
        const Eigen::Vector2d p = line + dir * s;
        city.props.addBox({p.x(), p.y(), city.groundHeight(p.x(), p.y()) + height / 2}, {0.08, 0.08, height}, yaw);
    }
    const Eigen::Vector2d mid = line + dir * (length / 2) + inward * 0.05;  // rails behind the posts
    const double zm = city.groundHeight(mid.x(), mid.y());
    for (double h : {0.15, height - 0.15})
        city.props.addBox({mid.x(), mid.y(), zm + h}, {length, 0.03, 0.06}, yaw);
    for (double s = 0.1; s < length - 0.05; s += 0.16) {  // pickets 8 cm wide, half the frontage open
        const Eigen::Vector2d p = line + dir * s - inward * 0.02;
        city.props.addBox({p.x(), p.y(), city.groundHeight(p.x(), p.y()) + 0.05 + height / 2},
                          {0.08, 0.02, height}, yaw);
    }
}

void addBicycles(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                 const Eigen::Vector2d& inward, double length) {
    if (city.config.bicycles <= 0.0) return;
    Rng rng = localRng(origin + 3.0 * along, 0xB1C0);
    for (double s = 3.0; s + 3.0 < length; s += 10.0) {  // 10 m stretches along the building side
        if (!rng.chance(city.config.bicycles / 10.0)) continue;
        const double heading = std::atan2(along.y(), along.x()) + (rng.chance(0.5) ? 0.0 : kPi);
        const Eigen::Vector2d p = origin + along * (s + rng.uniform(0.0, 7.0)) - inward * rng.uniform(0.4, 0.7);
        city.props.addBicycle({p.x(), p.y(), city.groundHeight(p.x(), p.y())}, heading);
    }
}

void addGardenShrubs(City& city, const Eigen::Vector2d& front, const Eigen::Vector2d& along,
                     const Eigen::Vector2d& inward, double frontage, double depth) {
    if (depth < 2.0 || frontage < 3.0) return;
    Rng rng = localRng(front, 0x5A2B);
    const int shrubs = int(std::floor(city.config.garden_shrubs * frontage * depth / 100.0 +
                                      rng.uniform()));
    for (int k = 0; k < shrubs; ++k) {
        const double r = rng.uniform(0.5, 1.2), h = rng.uniform(0.6, 2.0);
        const Eigen::Vector2d p = front + along * rng.uniform(1.0, frontage - 1.0) +
                                  inward * rng.uniform(1.0, std::max(1.0, depth - 1.0));
        city.props.addFoliage({p.x(), p.y(), city.groundHeight(p.x(), p.y()) + h / 2},
                              {r, r, h / 2}, 0.4, 0.3, hash64(rng.integer(0, 1 << 30), k, 0x5A2B));
    }
}

void addFacadeUnits(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& inward, double height) {
    const double share = city.config.facade_units;
    if (share <= 0.0) return;
    Rng rng = localRng(a + b, 0xFACADE);
    const double length = (b - a).norm(), yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
    const Eigen::Vector2d dir = (b - a) / length;
    const double z0 = city.groundHeight(0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()));
    for (double floor = 3.0; floor + 3.0 <= std::min(height, 30.0); floor += 3.0) {
        for (double s = 1.0; s + 3.0 < length; s += 4.0) {
            if (!rng.chance(share)) continue;  // an air-conditioning unit under a window
            const Eigen::Vector2d p = a + dir * (s + rng.uniform(0.5, 2.5)) - inward * 0.25;
            city.structures.addBox({p.x(), p.y(), z0 + floor + 0.6}, {0.8, 0.5, 0.55}, yaw);
        }
        for (double s = 1.0; s + 4.0 < length; s += 8.0) {
            if (!rng.chance(share / 2)) continue;  // a balcony: slab and parapet
            const Eigen::Vector2d p = a + dir * (s + 2.0) - inward * 0.6;
            const Eigen::Vector2d rail = p - inward * 0.55;
            city.structures.addBox({p.x(), p.y(), z0 + floor}, {3.0, 1.2, 0.15}, yaw);
            city.structures.addBox({rail.x(), rail.y(), z0 + floor + 0.55}, {3.0, 0.1, 1.0}, yaw);
        }
    }
}

void addShopSigns(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  const Eigen::Vector2d& inward, double height) {
    const double share = city.config.shop_signs;
    if (share <= 0.0 || height < 8.0) return;
    Rng rng = localRng(a + 2.0 * b, 0x5165);
    const double length = (b - a).norm(), out_yaw = std::atan2(-inward.y(), -inward.x());
    const Eigen::Vector2d dir = (b - a) / length;
    const double z0 = city.groundHeight(0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()));
    for (double s = 1.0; s + 2.0 < length; s += 6.0) {
        if (!rng.chance(share)) continue;
        const double reach = rng.uniform(1.0, 3.0), tall = rng.uniform(1.0, 2.5),
                     bottom = rng.uniform(3.5, 10.0);
        const Eigen::Vector2d p = a + dir * (s + rng.uniform(0.0, 4.0)) - inward * (0.2 + reach / 2);
        city.structures.addBox({p.x(), p.y(), z0 + bottom + tall / 2}, {reach, 0.25, tall}, out_yaw);
    }
}

void addRailing(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                const Eigen::Vector2d& inward, double length, double offset) {
    if (city.config.railings <= 0.0 ||
        hashUniform(positionHash(origin, 0x2A11)) >= city.config.railings)
        return;
    const double yaw = std::atan2(along.y(), along.x());
    const Eigen::Vector2d line = origin - inward * offset;
    for (double s = 2.0; s < length - 2.0; s += 2.0) {  // open at the crossings
        const Eigen::Vector2d p = line + along * s, mid = line + along * (s + 1.0);
        const double z = city.groundHeight(p.x(), p.y()), zm = city.groundHeight(mid.x(), mid.y());
        city.props.addBox({p.x(), p.y(), z + 0.55}, {0.06, 0.06, 1.1}, yaw);
        if (s + 2.0 < length - 2.0)
            for (double h : {1.05, 0.55})
                city.props.addBox({mid.x(), mid.y(), zm + h}, {2.0, 0.05, 0.06}, yaw);
    }
}

void addCrossing(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                 const Eigen::Vector2d& inward, double length, double half_width) {
    Rng rng = localRng(origin - inward, 0xB21D6E);
    const bool bridge = rng.chance(city.config.footbridges);
    const bool gantry = !bridge && rng.chance(city.config.gantries);
    if (!bridge && !gantry) return;
    const double across = std::atan2(inward.y(), inward.x()), span = 2.0 * half_width;
    const Eigen::Vector2d c = origin + along * rng.uniform(0.3, 0.7) * length - inward * half_width;
    const double z = city.groundHeight(c.x(), c.y());
    const Eigen::Vector2d pier = inward * (half_width - 1.0);
    if (bridge) {
        city.structures.addBox({c.x(), c.y(), z + 5.6}, {span, 3.0, 1.0}, across);  // deck
        for (double side : {-1.4, 1.4}) {                                          // parapets
            const Eigen::Vector2d q = c + side * along;
            city.structures.addBox({q.x(), q.y(), z + 6.65}, {span, 0.2, 1.1}, across);
        }
    } else {
        city.props.addBox({c.x(), c.y(), z + 6.3}, {span, 0.4, 0.4}, across);  // the beam
        city.props.addBox({c.x(), c.y(), z + 5.4}, {3.5, 0.1, 1.6}, across);   // the sign
    }
    for (const Eigen::Vector2d& q : {Eigen::Vector2d(c + pier), Eigen::Vector2d(c - pier)})
        city.structures.addBox({q.x(), q.y(), z + 2.6}, {0.6, 0.6, 5.2}, 0.0);
}

}  // namespace ndtslam::sim
