// Pose graph (eq 11-12) on a simulated loop with known noisy odometry.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/graph/pose_graph.hpp"

using namespace ndtslam;
using namespace ndtslam::graph;

namespace {
// A 40 x 40 m square driven counter-clockwise, one node per 2 m (80 nodes).
std::vector<Eigen::Isometry3d> squareTruth() {
    std::vector<Eigen::Isometry3d> t;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int side = 0; side < 4; ++side)
        for (int k = 0; k < 20; ++k) {
            t.push_back(T);
            T = T * poseFromXYZRPY(2.0, 0, 0, 0, 0, k == 19 ? kPi / 2 : 0.0);
        }
    return t;
}

struct Built {
    PoseGraph graph;
    std::vector<Eigen::Isometry3d> truth, odom;
};

// Odometry with a 0.3 deg/step yaw bias and 1 cm noise; information for 2 cm / 0.5 deg.
void build(Built& b, bool loop, bool false_loop) {
    b.truth = squareTruth();
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0.0, 1.0);
    Matrix6d info = Matrix6d::Zero();
    info.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() / (0.02 * 0.02);
    info.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() / std::pow(deg2rad(0.5), 2);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    b.odom.push_back(T);
    b.graph.addNode(0.0, T);
    for (std::size_t i = 1; i < b.truth.size(); ++i) {
        const Eigen::Isometry3d rel = b.truth[i - 1].inverse() * b.truth[i] *
                                      poseFromXYZRPY(0.01 * n(rng), 0.01 * n(rng), 0, 0, 0, deg2rad(0.3));
        T = T * rel;
        b.odom.push_back(T);
        b.graph.addNode(double(i), T);
        b.graph.addEdge({int(i - 1), int(i), rel, info, false});
    }
    if (loop) {  // last node back to the first: the true relative pose
        const int last = int(b.truth.size()) - 1;
        b.graph.addEdge({last, 0, b.truth[std::size_t(last)].inverse() * b.truth[0], info, true});
    }
    if (false_loop)  // claims node 30 sits on node 70: 40 m away in truth
        b.graph.addEdge({70, 30, Eigen::Isometry3d::Identity(), info, true});
}

double meanError(const std::vector<Eigen::Isometry3d>& a, const std::vector<Eigen::Isometry3d>& b) {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += (a[i].translation() - b[i].translation()).norm();
    return s / double(a.size());
}
std::vector<Eigen::Isometry3d> posesOf(const PoseGraph& g) {
    std::vector<Eigen::Isometry3d> out;
    for (std::size_t i = 0; i < g.numNodes(); ++i) out.push_back(g.pose(int(i)));
    return out;
}
}  // namespace

TEST(PoseGraph, LoopClosureReducesTheOdometryError) {
    Built b;
    build(b, true, false);
    const double before = meanError(b.odom, b.truth);
    const OptimizeResult r = b.graph.optimize();
    const double after = meanError(posesOf(b.graph), b.truth);
    EXPECT_GT(before, 1.0);        // 24 deg of accumulated yaw bias: metres of drift
    EXPECT_LT(after, 0.25 * before);
    EXPECT_LT(r.final_cost, r.initial_cost);
    EXPECT_LT(b.graph.pose(0).translation().norm(), 1e-12);  // gauge held
}

TEST(PoseGraph, FalseLoopIsDownWeighted) {
    Built good, bad;
    build(good, true, false);
    build(bad, true, true);
    good.graph.optimize();
    bad.graph.optimize();
    // The wrong edge would pull node 70 onto node 30 (40 m); robust loss keeps the map.
    EXPECT_LT(meanError(posesOf(bad.graph), bad.truth), meanError(posesOf(good.graph), good.truth) + 0.5);
    EXPECT_GT((bad.graph.pose(70).translation() - bad.graph.pose(30).translation()).norm(), 30.0);
    EXPECT_FALSE(bad.graph.edgeActive(bad.graph.edges().size() - 1));  // the false loop
    EXPECT_TRUE(bad.graph.edgeActive(bad.graph.edges().size() - 2));   // the true one stays
}

TEST(PoseGraph, CovarianceGrowsAlongAnOpenChain) {
    Built b;
    build(b, false, false);
    b.graph.optimize();
    const std::vector<Matrix6d> cov = b.graph.marginalCovariances();
    ASSERT_EQ(cov.size(), b.graph.numNodes());
    double prev = 0.0;
    for (std::size_t i = 1; i < 20; ++i) {  // along the first side
        const double r = radius95(cov[i].topLeftCorner<3, 3>());
        EXPECT_GT(r, prev) << i;
        prev = r;
    }
    // Hand-derived for the first edge: sigma 2 cm per axis -> radius sqrt(7.815) * 0.02.
    EXPECT_NEAR(radius95(cov[1].topLeftCorner<3, 3>()), std::sqrt(7.814727903) * 0.02, 1e-4);
}

TEST(PoseGraph, SelectedInversionEqualsCeresCovariance) {
    // The square with its loop (fill-in across the whole graph), a robust loop edge, and the
    // same with GNSS-style priors instead of a held pose: every 6x6 marginal block equals
    // ceres::Covariance's (an independent method: sparse QR).
    for (int variant = 0; variant < 2; ++variant) {
        Built b;
        build(b, true, false);
        if (variant == 1)
            for (std::size_t i = 0; i < b.truth.size(); i += 7) {
                PositionPrior p;
                p.node = int(i);
                p.position = b.truth[i].translation();
                p.information = Eigen::Matrix3d::Identity() / 0.25;
                b.graph.addPositionPrior(p);
            }
        b.graph.optimize();
        const std::vector<Matrix6d> ours = b.graph.marginalCovariances();
        const std::vector<Matrix6d> ref = b.graph.marginalCovariances(PoseGraph::CovarianceMethod::Ceres);
        ASSERT_EQ(ours.size(), ref.size());
        ASSERT_EQ(ours.size(), b.graph.numNodes());
        for (std::size_t k = 0; k < ours.size(); ++k) {
            const double scale = std::max(1e-12, ref[k].norm());
            EXPECT_LT((ours[k] - ref[k]).norm(), 1e-6 * scale + 1e-12) << variant << " node " << k;
        }
        if (variant == 0) EXPECT_EQ(ours[0].norm(), 0.0);  // the held pose
        else EXPECT_GT(ours[0].norm(), 0.0);
    }
}

// GNSS: the drifting square without a loop, in a world rotated by 30 deg and shifted from the
// odometry frame, with a 0.3 m fix every 5th node and one 40 m multipath outlier.
TEST(PoseGraph, PositionPriorsAnchorTheDriftAndResistAnOutlier) {
    Built b;
    build(b, false, false);
    const Eigen::Isometry3d T_enu = poseFromXYZRPY(100, -50, 3, 0, 0, deg2rad(30));
    std::vector<Eigen::Isometry3d> truth_enu;
    for (const auto& t : b.truth) truth_enu.push_back(T_enu * t);
    b.graph.transformAll(T_enu);  // the 4-DoF alignment Slam computes: here given
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 0.3);
    for (int i = 0; i < int(b.truth.size()); i += 5) {
        PositionPrior p;
        p.node = i;
        p.position = truth_enu[std::size_t(i)].translation() + Eigen::Vector3d(n(rng), n(rng), n(rng));
        if (i == 40) p.position += Eigen::Vector3d(40, 0, 0);
        p.information = Eigen::Matrix3d::Identity() / (0.3 * 0.3);
        b.graph.addPositionPrior(p);
    }
    b.graph.addUpPrior({0, Eigen::Vector3d::UnitZ(), deg2rad(5)});
    const double before = meanError(posesOf(b.graph), truth_enu);
    b.graph.optimize(100);
    const double after = meanError(posesOf(b.graph), truth_enu);
    EXPECT_GT(before, 1.0);
    EXPECT_LT(after, 0.3);  // at the fixes' own noise level, the outlier bounded by Huber
    EXPECT_LT((b.graph.pose(40).translation() - truth_enu[40].translation()).norm(), 1.0);
    // No pose is held: every node has a covariance; at a fix node it is below the fix's own
    // (sqrt(7.815) x 0.3 m: the odometry adds information), and the end of the chain is far
    // better known than the end of the same chain without priors.
    const auto cov = b.graph.marginalCovariances();
    ASSERT_EQ(cov.size(), b.graph.numNodes());
    EXPECT_LT(radius95(cov[75].topLeftCorner<3, 3>()), std::sqrt(7.814727903) * 0.3);
    EXPECT_GT(radius95(cov[0].topLeftCorner<3, 3>()), 0.0);
    Built open;
    build(open, false, false);
    open.graph.optimize();
    EXPECT_LT(radius95(cov.back().topLeftCorner<3, 3>()),
              0.5 * radius95(open.graph.marginalCovariances().back().topLeftCorner<3, 3>()));
    PositionPrior bad;
    bad.node = 999;
    EXPECT_THROW(b.graph.addPositionPrior(bad), Error);
    bad.node = 0;
    bad.information = -Eigen::Matrix3d::Identity();
    EXPECT_THROW(b.graph.addPositionPrior(bad), Error);
}

TEST(PoseGraph, BadEdgesAreErrors) {
    PoseGraph g;
    g.addNode(0, Eigen::Isometry3d::Identity());
    g.addNode(1, Eigen::Isometry3d::Identity());
    EXPECT_THROW(g.addEdge({0, 5, Eigen::Isometry3d::Identity(), Matrix6d::Identity(), false}), Error);
    EXPECT_THROW(g.addEdge({0, 1, Eigen::Isometry3d::Identity(), -Matrix6d::Identity(), false}), Error);
}

#include "ndtslam/graph/slam.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "test_util.hpp"

TEST(LoopClosure, VerifiesARevisitAndRejectsAnotherPlace) {
    const test::ScanPair p = test::loadPair("kitti00_51_50");
    LoopConfig cfg;
    ndt::NdtConfig ndt;
    // A revisit seen from a guess 1 m / 5 deg off (as the drifted graph would give).
    const LoopCheck good =
        verifyLoop(p.source, p.target, p.T_target_source * test::perturbation(1.0, 5.0, 1), cfg, ndt);
    EXPECT_TRUE(good.ok) << good.registration.mean_residual_m << " " << good.registration.matched_fraction;
    EXPECT_LT(translationError(good.registration.T_target_source, p.T_target_source), 0.05);
    // Another street (KITTI 07) claimed as the same place.
    const PointCloud other = io::readPointCloud(test::dataPath("kitti07_keyframes/000002/points.bin"));
    const LoopCheck bad = verifyLoop(p.source, other, Eigen::Isometry3d::Identity(), cfg, ndt);
    EXPECT_FALSE(bad.ok) << bad.registration.mean_residual_m << " " << bad.registration.matched_fraction;
}

// Degenerate scenes, hand-built: 32,000 rays a scan in random directions within
// -15..+15 deg of elevation (1 cm range noise) cast against planes.
namespace {
struct Plane {
    Eigen::Vector3d n;
    double d;  // n . p = d
};
PointCloud castPlanes(const std::vector<Plane>& planes, const Eigen::Isometry3d& T, std::mt19937& rng) {
    // Random directions (a non-repetitive pattern): the rings of a spinning sensor fall on the
    // same places of a plane in every scan and make NDT stick at zero motion in a scene of
    // nothing but planes (measured), which is not what this test is about.
    std::normal_distribution<double> noise(0.0, 0.01);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    PointCloud c;
    for (int l = 0; l < 32; ++l) {
        for (int a = 0; a < 1000; ++a) {
            const double el = deg2rad(-15.0 + 30.0 * u(rng)), az = 2.0 * kPi * u(rng);
            const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
            const Eigen::Vector3d o = T.translation(), dw = T.linear() * dir;
            double best = 80.0;
            for (const Plane& p : planes) {
                const double den = p.n.dot(dw);
                if (std::abs(den) < 1e-9) continue;
                const double r = (p.d - p.n.dot(o)) / den;
                if (r > 0.5 && r < best) best = r;
            }
            if (best < 80.0) c.points.push_back(((best + noise(rng)) * dir).cast<float>());
        }
    }
    return c;
}
struct DegenerateRun {
    std::size_t flagged = 0, steps = 0;
    Eigen::Matrix3d last_cov = Eigen::Matrix3d::Zero();
    double last_radius = 0.0, end_x = 0.0;
};
// Drives 1 m a scan along x: the first `lead` scans also see a cross wall 40 m ahead (x is
// observable there, the odometry learns the speed), then only `planes`.
DegenerateRun driveThrough(const std::vector<Plane>& planes, double ratio, int scans = 25, int lead = 6) {
    SlamConfig cfg;
    cfg.odometry = odometry::OdometryConfig::forMode(odometry::Mode::Default);
    cfg.odometry.degenerate.t = ratio;
    cfg.odometry.degenerate.r = ratio / 10.0;
    cfg.loop.enabled = false;
    cfg.radius95_per_m = 0.0;  // the graph's own radius, from its marginal covariance
    cfg.radius95_scale = 1.0;
    Slam slam(cfg);
    std::mt19937 rng(3);
    DegenerateRun out;
    for (int k = 0; k < scans; ++k) {
        std::vector<Plane> scene = planes;
        if (k < lead) scene.push_back({Eigen::Vector3d::UnitX(), 40.0});
        const auto s = slam.process(0.1 * k, castPlanes(scene, poseFromXYZRPY(1.0 * k, 0, 0, 0, 0, 0), rng));
        if (k >= lead) out.flagged += s.degenerate ? 1 : 0;
        ++out.steps;
    }
    slam.finish();
    const auto cov = slam.graph().marginalCovariances();
    if (!cov.empty()) out.last_cov = cov.back().topLeftCorner<3, 3>();
    out.last_radius = slam.radius95().back();
    out.end_x = slam.optimized().back().translation().x();
    return out;
}
}  // namespace

TEST(Degenerate, TunnelIsFlaggedAndItsCovarianceGrowsAlongTheTunnel) {
    // Walls 5 m either side, floor 1.9 m below, ceiling 4 m above, featureless along x.
    const std::vector<Plane> tunnel = {{Eigen::Vector3d::UnitY(), 5.0}, {Eigen::Vector3d::UnitY(), -5.0},
                                       {Eigen::Vector3d::UnitZ(), -1.9}, {Eigen::Vector3d::UnitZ(), 4.0}};
    const DegenerateRun on = driveThrough(tunnel, 0.02), off = driveThrough(tunnel, 0.0);
    EXPECT_EQ(on.steps, 25u);    // odometry went on through every scan
    EXPECT_EQ(on.flagged, 19u);  // every scan in the tunnel
    EXPECT_EQ(off.flagged, 0u);
    // Inside, the scans cannot tell x: NDT alone falls behind (its cells fake a constraint along
    // the walls; measured 20.5 m of the true 24 with the ground term holding z, roll and pitch
    // and half the floor's points in NDT, 16.8 m with all of them, under 12 m without the
    // ground term), constant velocity along the weak direction carries on.
    EXPECT_NEAR(on.end_x, 24.0, 2.0);
    // The control: the scans hold no information along x, so no matcher can follow there
    // without the remedy (a matcher that did would be reading the walls' sampling, not the
    // motion); this checks the scene is degenerate, not today's NDT.
    EXPECT_LT(off.end_x, 22.0);
    // The covariance's main axis is the tunnel's (x), far larger than across it.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(on.last_cov);
    EXPECT_GT(std::abs(es.eigenvectors().col(2).x()), 0.95);
    EXPECT_GT(on.last_cov(0, 0), 10.0 * on.last_cov(1, 1));
    EXPECT_GT(on.last_radius, 1.0);  // metres after 19 m without a constraint along x
}

// The "geometry" edge model by hand: a tunnel's plane Hessian (no plane constrains x;
// H_tt = diag(0, 2, 2), rotation block diag(8, 8, 8)), U = 0.5, C_p = 1. Mean translation
// eigenvalue 4/3, so info = H / (1 * 0.5 * 4/3) = 1.5 H: y and z 3.0, rotation 12.0, x the
// floor (1e-6 of the largest, 12e-6). With the edge frame turned 90 deg about z against the
// scan's (edge x = scan y), the weak direction is the edge's y.
TEST(Degenerate, GeometryEdgeInformationByHand) {
    Matrix6d H = Matrix6d::Zero();
    H.diagonal() << 0.0, 2.0, 2.0, 8.0, 8.0, 8.0;
    const Matrix6d a = uncertainty::geometryInformation(H, 0.5, 1.0, Eigen::Matrix3d::Identity());
    EXPECT_NEAR(a(1, 1), 3.0, 1e-9);
    EXPECT_NEAR(a(2, 2), 3.0, 1e-9);
    EXPECT_NEAR(a(3, 3), 12.0, 1e-9);
    EXPECT_NEAR(a(0, 0), 12e-6, 1e-12);
    EXPECT_NEAR(a(0, 1), 0.0, 1e-12);
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Matrix6d b = uncertainty::geometryInformation(H, 0.5, 1.0, Rz);  // edge x -> scan y
    EXPECT_NEAR(b(0, 0), 3.0, 1e-9);
    EXPECT_NEAR(b(1, 1), 12e-6, 1e-9);
    EXPECT_NEAR(b(2, 2), 3.0, 1e-9);
    // 30 deg: the edge's x axis is (cos 30, sin 30, 0) in the scan's frame, so info_xx =
    // 1.5 (sin^2 30 x 2) = 0.75 and info_xy = 1.5 (sin 30 cos 30 x 2) = +1.299 (the opposite
    // sign if the rotation were taken the other way).
    const Eigen::Matrix3d R30 = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Matrix6d e = uncertainty::geometryInformation(H, 0.5, 1.0, R30);
    EXPECT_NEAR(e(0, 0), 0.75, 1e-5);
    EXPECT_NEAR(e(0, 1), 1.5 * std::sqrt(3.0) / 2.0, 1e-5);
    // An isotropic scene gives eq 9's translation information, 1 / (C_p^2 U), at any level of H.
    Matrix6d iso = Matrix6d::Identity() * 7.0;
    const Matrix6d c = uncertainty::geometryInformation(iso, 0.25, 2.0, Eigen::Matrix3d::Identity());
    EXPECT_NEAR(c(0, 0), 1.0 / (4.0 * 0.25), 1e-9);
    // No translation information at all: zero (the caller falls back to eq 8-10).
    EXPECT_TRUE(uncertainty::geometryInformation(Matrix6d::Zero(), 0.5, 1.0, Eigen::Matrix3d::Identity()).isZero(0.0));
    EXPECT_EQ(graph::edgeModelFromString("geometry"), EdgeModel::Geometry);
    EXPECT_EQ(toString(EdgeModel::Geometry), "geometry");
}

// The drift model of the 95 % radius: floor + per metre along the optimised trajectory, times
// exp(gain x the mean moving vehicles per matched scan so far). A stand-in object filter drops
// nothing and reports k moving vehicles at scan k: the first scan is not matched, so the mean at
// scan k >= 1 is (1 + ... + k) / k = (k + 1) / 2.
TEST(Slam, DriftRadiusGrowsWithTheDistanceTravelled) {
    SlamConfig cfg;
    cfg.odometry = odometry::OdometryConfig::forMode(odometry::Mode::Default);
    cfg.odometry.remove_moving = true;
    cfg.loop.enabled = false;
    cfg.radius95_per_m = 0.01;
    cfg.radius95_floor_m = 0.05;
    cfg.radius95_moving_gain = 0.2;
    Slam slam(cfg);
    auto calls = std::make_shared<int>(-1);
    odometry::Odometry::PointFilter pf;
    pf.detect = [](const PointCloud&) { return std::any(0); };
    pf.apply = [calls](const PointCloud& scan, const std::any&, const Eigen::Isometry3d&, double, std::size_t& removed,
                       PointCloud*) {
        ++*calls;
        removed = 0;
        return scan;
    };
    pf.moving = [calls] { return *calls; };
    slam.setPointFilter(pf);
    std::mt19937 rng(4);
    // A box of walls 5 m / 40 m around and a floor: observable in every direction.
    const std::vector<Plane> room = {{Eigen::Vector3d::UnitY(), 5.0}, {Eigen::Vector3d::UnitY(), -5.0},
                                     {Eigen::Vector3d::UnitX(), 40.0}, {Eigen::Vector3d::UnitX(), -20.0},
                                     {Eigen::Vector3d::UnitZ(), -1.9}};
    for (int k = 0; k < 12; ++k) slam.process(0.1 * k, castPlanes(room, poseFromXYZRPY(0.5 * k, 0, 0, 0, 0, 0), rng));
    slam.finish();
    ASSERT_EQ(slam.distance().size(), 12u);
    EXPECT_EQ(slam.distance().front(), 0.0);
    EXPECT_NEAR(slam.distance().back(), 5.5, 0.1);  // 11 steps of 0.5 m
    for (std::size_t k = 0; k < 12; ++k) {
        if (k > 0) {
            EXPECT_GE(slam.distance()[k], slam.distance()[k - 1]);
        }
        const double mean = k == 0 ? 0.0 : 0.5 * double(k + 1);
        EXPECT_DOUBLE_EQ(slam.movingMean()[k], mean) << k;
        EXPECT_NEAR(slam.radius95()[k], 0.05 + 0.01 * slam.distance()[k] * std::exp(0.2 * mean), 1e-12) << k;
    }
    EXPECT_EQ(*calls, 11);
}

TEST(Degenerate, OpenFieldAndSparseScansAreFlaggedAndSurvived) {
    const std::vector<Plane> field = {{Eigen::Vector3d::UnitZ(), -1.9}};
    const DegenerateRun f = driveThrough(field, 0.02, 16);
    EXPECT_EQ(f.steps, 16u);
    EXPECT_EQ(f.flagged, 10u);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(f.last_cov);
    EXPECT_LT(std::abs(es.eigenvectors().col(2).z()), 0.2);  // weak in the ground plane, not in height
    // Sparse scans in a normal drive: 50 points (flagged, matched) and 5 points (flagged, not
    // matched: the constant-velocity prediction), then back to full scans.
    Slam slam(SlamConfig{});
    std::mt19937 rng(4);
    const std::vector<Plane> street = {{Eigen::Vector3d::UnitY(), 5.0}, {Eigen::Vector3d::UnitY(), -5.0},
                                       {Eigen::Vector3d::UnitZ(), -1.9}, {Eigen::Vector3d::UnitX(), 40.0},
                                       {Eigen::Vector3d(1, 1, 0).normalized(), 30.0}};
    std::vector<odometry::OdometryStep> steps;
    for (int k = 0; k < 12; ++k) {
        PointCloud c = castPlanes(street, poseFromXYZRPY(0.5 * k, 0, 0, 0, 0, 0), rng);
        if (k == 6) c.points.resize(50);
        if (k == 7) c.points.resize(5);
        steps.push_back(slam.process(0.1 * k, c));
    }
    slam.finish();
    EXPECT_TRUE(steps[6].degenerate);
    EXPECT_FALSE(steps[6].verdict.reliable);  // fewer points than min_points
    EXPECT_TRUE(steps[7].degenerate);
    EXPECT_TRUE(steps[7].skipped);
    EXPECT_FALSE(steps[8].skipped);
    // Predicted: scan 6's motion once more.
    const Eigen::Isometry3d& T5 = steps[5].T_world_sensor;
    const Eigen::Isometry3d& T6 = steps[6].T_world_sensor;
    const Eigen::Isometry3d predicted = T6 * (T5.inverse() * T6);
    EXPECT_LT((steps[7].T_world_sensor.translation() - predicted.translation()).norm(), 1e-6);
    // No step that is wrong by more than 0.2 m against the truth (0.5 m a scan along x) is
    // called reliable.
    for (std::size_t k = 0; k < steps.size(); ++k) {
        if (std::abs(steps[k].T_world_sensor.translation().x() - 0.5 * double(k)) > 0.2) {
            EXPECT_FALSE(steps[k].verdict.reliable) << "scan " << k;
        }
    }
}
