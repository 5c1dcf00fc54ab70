#pragma once
// The texture of a street the city generator adds around its blocks, buildings and kerbs:
// parked cars, hedges and facade units. Each piece draws from its own random stream (a hash of
// where it is), so the city's main stream, and with it every block and building, stays the same.
#include <Eigen/Geometry>
#include <vector>

#include "ndtslam/sim/city.hpp"

namespace ndtslam::sim {

// A hash of a place (to the centimetre) and of what is placed there: the seed of each piece
// of texture, apart from the city's main stream.
std::uint64_t positionHash(const Eigen::Vector2d& p, std::uint64_t what);

// Parked cars in 6 m bays along one block edge's kerb, `kerb_offset` m from the block edge
// towards the street, skipping bays within 1 m of the poles at `poles` (arc lengths).
void addParkedCars(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                   const Eigen::Vector2d& inward, double length, double kerb_offset,
                   const std::vector<double>& poles);

// A hedge along a lot's frontage from a to b (foliage about 1.5 m high and 1 m deep), its
// street side `inset` m inside the block edge.
void addHedge(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
              const Eigen::Vector2d& inward, double inset);

// A picket fence (posts every 2.5 m or less, two rails, 8 cm pickets 16 cm apart, 0.8-1.2 m
// high) along a lot's frontage from a to b, `inset` m inside the block edge.
void addGardenFence(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& inward, double inset);

// Bicycles parked along the building side of one block edge's sidewalk, city.config.bicycles
// per 100 m on average, parallel to the street.
void addBicycles(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                 const Eigen::Vector2d& inward, double length);

// Bushes in the front garden of a lot: `frontage` m along from `front`, `depth` m deep.
void addGardenShrubs(City& city, const Eigen::Vector2d& front, const Eigen::Vector2d& along,
                     const Eigen::Vector2d& inward, double frontage, double depth);

// Air-conditioning units and balconies on the street facade from a to b of a building of
// `height` m (facing -inward), floor by floor up to 30 m.
void addFacadeUnits(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& inward, double height);

// Shop signs on the street facade from a to b (facing -inward), boards projecting 1-3 m over
// the sidewalk.
void addShopSigns(City& city, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                  const Eigen::Vector2d& inward, double height);

// Pedestrian railings (1.1 m, posts every 2 m, top and middle rails) along one block edge's
// kerb, `offset` m from the block edge towards the street.
void addRailing(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                const Eigen::Vector2d& inward, double length, double offset);

// Now and then a footbridge (deck 5.1 m above the road, parapets, piers on the sidewalks) or
// an overhead sign gantry across the street beside one block edge; `half_width` is the street
// centre line to the block edge.
void addCrossing(City& city, const Eigen::Vector2d& origin, const Eigen::Vector2d& along,
                 const Eigen::Vector2d& inward, double length, double half_width);

}  // namespace ndtslam::sim
