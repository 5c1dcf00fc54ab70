#pragma once
// PCL's NDT behind a PCL-free interface: this object file is built without -march=native so
// that it agrees with libpcl (see cmake/CompilerOptions.cmake).
#include <array>
#include <memory>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::bench {

struct PclNdtSettings {
    double resolution = 1.0, step_size = 0.1, epsilon = 0.01, outlier_ratio = 0.55;
    int max_iterations = 35;
};

class PclNdt {
public:
    PclNdt(const PointCloud& source, const PointCloud& target, const PclNdtSettings& s);
    ~PclNdt();
    // setInputTarget + setInputSource + align from identity; returns T (row-major 4x4).
    std::array<double, 16> run(int& iterations);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ndtslam::bench
