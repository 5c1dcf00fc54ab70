// The road normal of a scan and the height consistency of a trajectory, against the
// simulator's exact ground and poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "ndtslam/odometry/odometry.hpp"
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
// a height drift of 1 cm a metre is seen as such. The carriageway is flat across: a cambered
// one's plane spans both sides of the crown and so lies about a degree off the lane's.
TEST(Vertical, TrueTrajectoryStaysOnTheRoadAndAHeightDriftDoesNot) {
    sim::ScenarioConfig cfg = sim::scenarioPreset("exp5-suburban-normal");
    cfg.duration = 8.0;
    cfg.camber = 0.0;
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

// A flat road seen by lasers whose elevations all read e too low: the same road from two
// places 4 m apart gives e back, whatever the road's grade and curvature (the same road on both
// sides) and the poses' relative height, roll and pitch errors (taken up by the plane).
TEST(ElevationError, ACommonElevationErrorIsRecoveredFromTwoViewsOfOneRoad) {
    const double e = -0.3, mount = 1.8;
    auto roadFrom = [&](const Eigen::Isometry3d& T_world_sensor, double grade, double curvature) {
        PointCloud c;
        for (int ring = 0; ring < 24; ++ring)
            for (int k = 0; k < 720; ++k) {
                const double el = deg2rad(-24.0 + 0.9 * ring), az = deg2rad(0.5 * k);
                const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
                // The ray's hit on the road z = grade x + curvature x^2 (world), by bisection.
                const Eigen::Vector3d o = T_world_sensor.translation(), d = T_world_sensor.linear() * dir;
                double lo = 0.0, hi = 60.0;
                for (int it = 0; it < 60; ++it) {
                    const double m = 0.5 * (lo + hi);
                    const Eigen::Vector3d p = o + m * d;
                    (p.z() > grade * p.x() + curvature * p.x() * p.x() ? lo : hi) = m;
                }
                if (hi >= 60.0) continue;
                c.points.push_back((T_world_sensor.inverse() * (o + lo * d)).cast<float>());
            }
        odometry::raiseElevations(c, e);  // what the miscalibrated sensor reports
        return odometry::roadPoints(c, odometry::elevationRoadConfig());
    };
    for (const auto& [grade, curvature] : {std::pair{0.0, 0.0}, std::pair{0.04, 0.002}}) {
        Eigen::Isometry3d A = poseFromXYZRPY(0.0, 0.0, mount, 0.0, 0.0, 0.0);
        Eigen::Isometry3d B = poseFromXYZRPY(4.0, 0.3, 4.0 * grade + 16.0 * curvature + mount, 0.0, 0.0, 0.05);
        const PointCloud ra = roadFrom(A, grade, curvature), rb = roadFrom(B, grade, curvature);
        // The world poses the odometry would hold: B off by 2 cm up and 0.1 deg in pitch.
        const Eigen::Isometry3d B_est = B * poseFromXYZRPY(0.0, 0.0, 0.02, 0.0, deg2rad(0.1), 0.0);
        const auto got = odometry::elevationErrorFromPair(ra, A, rb, B_est);
        ASSERT_TRUE(got.has_value());
        EXPECT_NEAR(*got, -e, 0.02) << "grade " << grade;
    }
    // Seen from one place twice there is no difference of ranges to measure.
    const Eigen::Isometry3d A = poseFromXYZRPY(0.0, 0.0, mount, 0.0, 0.0, 0.0);
    const PointCloud r = roadFrom(A, 0.0, 0.0);
    EXPECT_FALSE(odometry::elevationErrorFromPair(r, A, r, A).has_value());
    EXPECT_FALSE(odometry::elevationErrorFromPair(PointCloud{}, A, r, A).has_value());
}

// KITTI's HDL-64E is known to need its elevations raised by about 0.22 deg (the value its users
// apply). Two of its full-resolution scans 3 m apart, at their ground-truth poses, say so.
TEST(ElevationError, KittisScansNeedTheirKnownCorrection) {
    const std::string dir = std::string(NDTSLAM_TEST_DATA) + "/kitti00/";
    const PointCloud a = io::readPointCloud(dir + "full_resolution/000000.bin"),
                     b = io::readPointCloud(dir + "full_resolution/000004.bin");
    // Their relative pose by NDT (KITTI's ground truth for its first frames disagrees with
    // the scans by decimetres); the plane of the fit takes up what NDT gets wrong in height,
    // roll and pitch.
    ndt::NdtConfig nc;
    const ndt::RegistrationResult m =
        ndt::alignMultiResolution(voxelDownsample(b, 0.3), voxelDownsample(a, 0.3), Eigen::Isometry3d::Identity(), nc,
                                  {8.0, 4.0, 2.0, 1.0});
    ASSERT_TRUE(m.converged);
    ASSERT_GT(m.T_target_source.translation().norm(), 2.5);
    const odometry::RoadConfig rc = odometry::elevationRoadConfig();
    const auto e = odometry::elevationErrorFromPair(odometry::roadPoints(a, rc), Eigen::Isometry3d::Identity(),
                                                    odometry::roadPoints(b, rc), m.T_target_source);
    ASSERT_TRUE(e.has_value());
    EXPECT_NEAR(*e, 0.22, 0.07);
}

TEST(ElevationError, SummaryIsTheMedianAndQuartiles) {
    const odometry::ElevationError s = odometry::summarizeElevationError({0.5, 0.1, 0.3, 0.2, 0.4});
    EXPECT_EQ(s.pairs, 5u);
    EXPECT_DOUBLE_EQ(s.median_deg, 0.3);
    EXPECT_DOUBLE_EQ(s.p25_deg, 0.2);
    EXPECT_DOUBLE_EQ(s.p75_deg, 0.4);
    EXPECT_EQ(odometry::summarizeElevationError({}).pairs, 0u);
}

}  // namespace
