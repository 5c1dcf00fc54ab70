#include "pcl_ndt.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

namespace ndtslam::bench {

struct PclNdt::Impl {
    pcl::PointCloud<pcl::PointXYZ>::Ptr source{new pcl::PointCloud<pcl::PointXYZ>};
    pcl::PointCloud<pcl::PointXYZ>::Ptr target{new pcl::PointCloud<pcl::PointXYZ>};
    PclNdtSettings settings;
};

PclNdt::PclNdt(const PointCloud& source, const PointCloud& target, const PclNdtSettings& s)
    : impl_(new Impl) {
    for (const auto& p : source.points) impl_->source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    for (const auto& p : target.points) impl_->target->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    impl_->settings = s;
}

PclNdt::~PclNdt() = default;

std::array<double, 16> PclNdt::run(int& iterations) {
    const PclNdtSettings& s = impl_->settings;
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    ndt.setResolution(float(s.resolution));
    ndt.setStepSize(s.step_size);
    ndt.setTransformationEpsilon(s.epsilon);
    ndt.setMaximumIterations(s.max_iterations);
    ndt.setOulierRatio(s.outlier_ratio);  // sic: PCL 1.13 spelling
    ndt.setInputTarget(impl_->target);
    ndt.setInputSource(impl_->source);
    pcl::PointCloud<pcl::PointXYZ> out;
    ndt.align(out);
    iterations = ndt.getFinalNumIteration();
    const Eigen::Matrix4f M = ndt.getFinalTransformation();
    std::array<double, 16> T;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) T[std::size_t(4 * r + c)] = M(r, c);
    return T;
}

}  // namespace ndtslam::bench
