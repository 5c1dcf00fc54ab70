// The PointCloud2 decoder on its own: a layout from the first 32 bytes, the rest as data.
// Layout: height, width, point_step, row_step (uint16 each), the big-endian flag, the field
// count - 1, then per field a byte (name = b % 8, datatype = 1 + (b / 8) % 8: INT8 ... FLOAT64)
// and its offset (% 128), from byte 10 (fuzz/make_corpus.py writes seeds in it).
#include <cstring>

#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/pointcloud2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 32) return 0;
    ndtslam::io::PointCloud2View v;
    std::uint16_t h, w, ps, rs;
    std::memcpy(&h, data, 2);
    std::memcpy(&w, data + 2, 2);
    std::memcpy(&ps, data + 4, 2);
    std::memcpy(&rs, data + 6, 2);
    v.height = h % 64;
    v.width = w % 4096;
    v.point_step = ps % 128;
    v.row_step = rs;
    v.is_bigendian = data[8] & 1;
    static const char* names[] = {"x", "y", "z", "intensity", "time", "t", "timestamp", "ring"};
    const int nf = 1 + data[9] % 8;
    for (int f = 0; f < nf; ++f)
        v.fields.push_back({names[data[10 + 2 * f] % 8], std::uint32_t(data[11 + 2 * f] % 128),
                            std::uint8_t(1 + (data[10 + 2 * f] / 8) % 8), 1});
    v.data = data + 32;
    v.data_size = size - 32;
    try {
        const ndtslam::PointCloud c = ndtslam::io::decodePointCloud2(v, 100.0, "fuzz");
        for (const auto& p : c.points)
            if (!p.allFinite()) __builtin_trap();
        if (c.hasTime())
            for (float t : c.time)
                if (!(t >= -1.0f && t <= 1.0f)) __builtin_trap();  // ignored unless within 1 s of the stamp
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
