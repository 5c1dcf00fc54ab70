// PCD, PLY and KITTI .bin readers: the first byte picks the format, the rest is the file.
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    static const char* ext[] = {".pcd", ".ply", ".bin"};
    const std::string path = ndtslam::fuzz::inputFile(data + 1, size - 1, ext[data[0] % 3]);
    try {
        const ndtslam::PointCloud c = ndtslam::io::readPointCloud(path);
        for (const auto& p : c.points)
            if (!p.allFinite()) __builtin_trap();  // readers drop non-finite points
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
