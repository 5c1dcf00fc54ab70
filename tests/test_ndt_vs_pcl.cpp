// Against the reference: pcl::NormalDistributionsTransform on the same clouds and settings.
// Ours must land within 2 cm / 0.1 deg of PCL's result, or closer to the ground truth.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include "ndtslam/core/se3.hpp"
#include "ndtslam/ndt/registration.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;

namespace {
pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const PointCloud& c) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
    out->reserve(c.size());
    for (const auto& p : c.points) out->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    return out;
}
}  // namespace

class VsPcl : public ::testing::TestWithParam<std::string> {};

TEST_P(VsPcl, AsCloseAsPclOrCloserToGroundTruth) {
    const ScanPair p = loadPair(GetParam());
    // Settings at which PCL reaches the ground truth (see the issue): res 2, eps 1e-4.
    const double res = 2.0, eps = 1e-4, step = 0.1;
    const int iters = 35;
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    ndt.setResolution(float(res));
    ndt.setStepSize(step);
    ndt.setTransformationEpsilon(eps);
    ndt.setMaximumIterations(iters);
    ndt.setOulierRatio(0.55);  // sic: PCL 1.13 spelling
    ndt.setInputTarget(toPcl(p.target));
    ndt.setInputSource(toPcl(p.source));
    pcl::PointCloud<pcl::PointXYZ> aligned;
    ndt.align(aligned, Eigen::Matrix4f::Identity());
    Eigen::Isometry3d T_pcl;
    T_pcl.matrix() = ndt.getFinalTransformation().cast<double>();

    ndt::NdtConfig cfg;
    cfg.resolution = res;
    cfg.transformation_epsilon = eps;
    cfg.step_size = step;
    cfg.max_iterations = iters;
    for (ndt::NeighborSearch m : {ndt::NeighborSearch::Direct1, ndt::NeighborSearch::Direct7,
                                  ndt::NeighborSearch::Direct27, ndt::NeighborSearch::Radius}) {
        cfg.neighbors = m;
        ndt::Registration reg(cfg);
        reg.setTarget(p.target);
        const ndt::RegistrationResult r = reg.align(p.source);
        const Eigen::Isometry3d& T = r.T_target_source;
        const double dt = translationError(T, T_pcl), dr = rad2deg(rotationError(T, T_pcl));
        const double ours = translationError(T, p.T_target_source);
        const double pcl_err = translationError(T_pcl, p.T_target_source);
        const double ours_r = rotationError(T, p.T_target_source);
        const double pcl_r = rotationError(T_pcl, p.T_target_source);
        const bool close = dt < 0.02 && dr < 0.1;
        const bool better = ours <= pcl_err && ours_r <= pcl_r + deg2rad(0.01);
        EXPECT_TRUE(close || better)
            << ndt::toString(m) << ": ours " << ours << " m / " << rad2deg(ours_r)
            << " deg from GT, PCL " << pcl_err << " m / " << rad2deg(pcl_r) << " deg; apart "
            << dt << " m / " << dr << " deg";
    }
}

INSTANTIATE_TEST_SUITE_P(RealPairs, VsPcl, ::testing::Values("small_gicp", "kitti00_51_50"));
