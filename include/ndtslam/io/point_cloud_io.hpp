#pragma once
#include <cstdio>
#include <limits>
#include <string>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam::io {

struct ReadOptions {
    // KITTI .bin record size in bytes: 16 (x,y,z,intensity), 12 (x,y,z), or 0 = decide from the
    // file (size divisible by only one of them, else the 4th float is checked to be intensity).
    int kitti_stride = 0;
    // The scan's time stamp (s), when known: absolute per-point times are taken relative to it.
    double stamp = std::numeric_limits<double>::quiet_NaN();
    // A file whose points are all NaN gives an empty cloud instead of an Error (a map to show,
    // not a scan to match).
    bool allow_empty = false;
};

struct ReadInfo {
    std::string format;              // "pcd", "ply", "kitti-bin"
    std::size_t points_in_file = 0;  // records in the file
    std::size_t dropped_nonfinite = 0;
    int kitti_stride = 0;  // stride used for KITTI files
    std::string time_field;  // the per-point time field used (empty: none, or ignored)
    std::string ring_field;  // the per-point ring field kept (empty: none)
    std::string time_note;   // why a time field was ignored, if it was
};

// Reads .pcd (ascii, binary, binary_compressed), .ply (ascii, binary) or KITTI .bin by
// extension. PCD and PLY fields for per-point time and ring are read with the names and units
// of the bag reader (io/pointcloud2.hpp), and a time field that cannot be one sweep's is
// ignored (ReadInfo::time_note says why). Non-finite points are dropped and counted. Throws
// ndtslam::Error naming the file for a missing, unreadable, truncated or corrupt file, an
// unknown extension, or no points.
PointCloud readPointCloud(const std::string& path, const ReadOptions& options = {},
                          ReadInfo* info = nullptr);

// False in a build without PCL: PCD and PLY files then cannot be read or written.
bool pcdPlySupported();

enum class PcdFormat { Ascii, Binary, BinaryCompressed };

// Writes a PCD (fields x y z [intensity]) through a temporary file renamed into place.
void writePcd(const std::string& path, const PointCloud& cloud,
              PcdFormat format = PcdFormat::Binary);

// A binary PCD (x y z, float32) written block by block, for clouds too large to hold at once:
// the header's counts are filled in by finish(), which renames the temporary file into place.
// Without finish() (an exception) the temporary file is removed.
class PcdStreamWriter {
public:
    explicit PcdStreamWriter(const std::string& path);  // throws Error naming the path
    ~PcdStreamWriter();
    PcdStreamWriter(const PcdStreamWriter&) = delete;
    PcdStreamWriter& operator=(const PcdStreamWriter&) = delete;
    void append(const std::vector<Eigen::Vector3f>& points);
    std::size_t finish();  // returns the number of points
    std::size_t points() const { return count_; }

private:
    std::string path_, tmp_;
    std::FILE* file_ = nullptr;
    std::size_t count_ = 0;
};

}  // namespace ndtslam::io
