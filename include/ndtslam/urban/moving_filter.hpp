#pragma once
// The moving-object filter as odometry takes it (Odometry::setPointFilter): detection in
// prepare(), on the thread that prepares the next scan; the moving judgement and the removal
// in process(). Installed by `ndtslam run` and bench/pipeline when remove_moving is on.
#include <any>
#include <memory>

#include "ndtslam/odometry/odometry.hpp"
#include "ndtslam/urban/traffic.hpp"

namespace ndtslam::urban {

inline odometry::Odometry::PointFilter odometryMovingFilter(double voxel) {
    auto f = std::make_shared<MovingObjectFilter>(movingFilterConfig(voxel));
    odometry::Odometry::PointFilter pf;
    pf.detect = [f](const PointCloud& scan) { return std::any(f->detect(scan)); };
    pf.apply = [f](const PointCloud& scan, const std::any& d, const Eigen::Isometry3d& T, double dt, std::size_t& removed,
                   PointCloud* alternative) {
        return f->apply(scan, std::any_cast<const MovingObjectFilter::Detection&>(d), T, dt, removed, alternative);
    };
    pf.moving = [f] { return f->lastMoving(); };
    return pf;
}

}  // namespace ndtslam::urban
