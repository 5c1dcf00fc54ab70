// The road normal of a scan and the height consistency of a trajectory, against the
// simulator's exact ground and poses.
#include <gtest/gtest.h>

#include <cmath>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/odometry/vertical.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/scenario.hpp"

using namespace ndtslam;

namespace {

// A flat plane tilted by a known angle, with a wall: the wall's foot must not tilt the fit.
TEST(Vertical, RoadNormalOfATiltedPlaneBesideAWall) {
    PointCloud c;
    const double slope = std::tan(deg2rad(3.0));  // rises along x
    for (int i = -40; i <= 40; ++i)
        for (int j = -40; j <= 40; ++j) {
            const double x = 0.5 * i, y = 0.5 * j;
            c.points.emplace_back(float(x), float(y), float(-1.8 + slope * x));
        }
    for (int i = -40; i <= 40; ++i)
        for (int h = 0; h < 20; ++h)  // a wall along x at y = 8 m, standing on the road
            c.points.emplace_back(float(0.5 * i), 8.0f, float(-1.8 + slope * 0.5 * i + 0.1 * h));
    const auto n = odometry::roadNormal(c);
    ASSERT_TRUE(n.has_value());
    const Eigen::Vector3d truth = Eigen::Vector3d(-slope, 0.0, 1.0).normalized();
    EXPECT_LT(rad2deg(std::acos(std::min(1.0, n->dot(truth)))), 0.05);
    const Eigen::Matrix3d L = odometry::levelRotation(*n);
    EXPECT_LT((L * *n - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
    EXPECT_FALSE(odometry::roadNormal(PointCloud{}).has_value());
}

// On a simulated suburban drive over hills: each scan's road normal, moved into the world by
// the true pose, is the ground's own normal there; the true trajectory stays on its road, and
// a height drift of 1 cm a metre is seen as such.
TEST(Vertical, TrueTrajectoryStaysOnTheRoadAndAHeightDriftDoesNot) {
    sim::ScenarioConfig cfg = sim::scenarioPreset("exp5-suburban-normal");
    cfg.duration = 8.0;
    const sim::Scenario sc = sim::makeScenario(cfg);
    const sim::LidarSimulator lidar(sc);
    std::vector<Eigen::Isometry3d> truth, drifted;
    std::vector<std::optional<Eigen::Vector3d>> roads;
    double travelled = 0.0;
    for (int k = 0; k < sc.scans(); k += 4) {
        const Eigen::Isometry3d T = sc.lidarPose(sc.scanTime(k));
        if (!truth.empty()) travelled += (T.translation() - truth.back().translation()).norm();
        truth.push_back(T);
        Eigen::Isometry3d D = T;
        D.translation().z() += 0.01 * travelled;
        drifted.push_back(D);
        roads.push_back(odometry::roadNormal(lidar.scan(k)));
        ASSERT_TRUE(roads.back().has_value()) << k;
        // The ground's normal under the sensor from the city's analytic height.
        const Eigen::Vector3d p = T.translation();
        const double h = 0.5, gx = (sc.city.groundHeight(p.x() + h, p.y()) -
                                     sc.city.groundHeight(p.x() - h, p.y())) / (2 * h);
        const double gy = (sc.city.groundHeight(p.x(), p.y() + h) -
                           sc.city.groundHeight(p.x(), p.y() - h)) / (2 * h);
        const Eigen::Vector3d ground = Eigen::Vector3d(-gx, -gy, 1.0).normalized();
        EXPECT_LT(rad2deg(std::acos(std::min(1.0, (T.linear() * *roads.back()).dot(ground)))), 0.5)
            << k;
    }
    ASSERT_GT(travelled, 10.0);
    const odometry::VerticalConsistency t = odometry::verticalConsistency(truth, roads);
    EXPECT_LT(std::abs(t.off_road_m), 0.002 * t.distance_m) << t.off_road_m;
    const odometry::VerticalConsistency d = odometry::verticalConsistency(drifted, roads);
    EXPECT_NEAR(d.off_road_m, 0.01 * d.distance_m, 0.003 * d.distance_m) << d.off_road_m;
    EXPECT_NEAR(d.mean_angle_deg, rad2deg(std::asin(0.01)), 0.2);
}

}  // namespace
