// A build without PCL: PCD and PLY files cannot be read or written (KITTI .bin and map.pcd's
// streamed writer need no PCL).
#include "ndtslam/core/error.hpp"
#include "pcd_ply.hpp"

namespace ndtslam::io {

namespace {
const char* const kNoPcl =
    "this ndtslam was built without PCL: PCD and PLY files are not available";
}

PointCloud readPcd(const std::string& path, double, ReadInfo&) { throw Error(path, kNoPcl); }
PointCloud readPly(const std::string& path, double, ReadInfo&) { throw Error(path, kNoPcl); }
void writePcd(const std::string& path, const PointCloud&, PcdFormat) { throw Error(path, kNoPcl); }
bool pcdPlySupported() { return false; }

}  // namespace ndtslam::io
