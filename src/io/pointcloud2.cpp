#include "ndtslam/io/pointcloud2.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "ndtslam/core/error.hpp"
#include "point_fields.hpp"

namespace ndtslam::io {

namespace {

std::size_t typeSize(std::uint8_t t) {
    switch (t) {
        case 1: case 2: return 1;
        case 3: case 4: return 2;
        case 5: case 6: case 7: return 4;
        case 8: return 8;
        default: return 0;
    }
}

bool isInteger(std::uint8_t t) { return t >= 1 && t <= 6; }

// Reads one value of type t at p, swapping bytes when the message's endianness differs from
// ours (x86 and ARM are little endian; a big-endian message needs the swap).
double readValue(const std::uint8_t* p, std::uint8_t t, bool swap) {
    std::uint8_t b[8];
    const std::size_t n = typeSize(t);
    std::memcpy(b, p, n);
    if (swap) std::reverse(b, b + n);
    switch (t) {
        case 1: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
        case 2: { std::uint8_t v; std::memcpy(&v, b, 1); return v; }
        case 3: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
        case 4: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
        case 5: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
        case 6: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
        case 7: { float v; std::memcpy(&v, b, 4); return v; }
        default: { double v; std::memcpy(&v, b, 8); return v; }
    }
}

const PointField2* findField(const std::vector<PointField2>& fields,
                             const std::vector<std::string>& names) {
    for (const std::string& n : names)
        for (const auto& f : fields)
            if (f.name == n) return &f;
    return nullptr;
}

}  // namespace

PointCloud decodePointCloud2(const PointCloud2View& m, double stamp, const std::string& where,
                             PointCloud2Info* info) {
    const PointField2* fx = findField(m.fields, {"x"});
    const PointField2* fy = findField(m.fields, {"y"});
    const PointField2* fz = findField(m.fields, {"z"});
    if (!fx || !fy || !fz) throw Error(where, "PointCloud2 without x, y and z fields");
    const PointField2* fi = findField(m.fields, detail::intensityFieldNames());
    const PointField2* ft = findField(m.fields, detail::timeFieldNames());
    const PointField2* fr = findField(m.fields, detail::ringFieldNames());
    for (const PointField2* f : {fx, fy, fz, fi, ft, fr}) {
        if (!f) continue;
        const std::size_t s = typeSize(f->datatype);
        if (s == 0) throw Error(where, "field '" + f->name + "' has unknown datatype " + std::to_string(f->datatype));
        if (std::uint64_t(f->offset) + s > m.point_step)
            throw Error(where, "field '" + f->name + "' at offset " + std::to_string(f->offset) +
                                   " does not fit point_step " + std::to_string(m.point_step));
    }
    const std::uint64_t n = std::uint64_t(m.height) * m.width;
    if (n > 0) {
        if (std::uint64_t(m.width) * m.point_step > m.row_step)
            throw Error(where, "row_step " + std::to_string(m.row_step) + " is less than width x point_step");
        if (std::uint64_t(m.height) * m.row_step > m.data_size)
            throw Error(where, "data holds " + std::to_string(m.data_size) + " bytes, height x row_step needs " +
                                   std::to_string(std::uint64_t(m.height) * m.row_step));
    }
    constexpr bool little = true;  // the platforms we build for
    const bool swap = m.is_bigendian == little;
    PointCloud c;
    c.reserve(std::size_t(n), fi != nullptr);
    std::vector<double> seconds;
    if (ft) seconds.reserve(std::size_t(n));
    bool ring_ok = true;
    std::size_t dropped = 0;
    for (std::uint32_t r = 0; r < m.height; ++r) {
        const std::uint8_t* row = m.data + std::size_t(r) * m.row_step;
        for (std::uint32_t k = 0; k < m.width; ++k) {
            const std::uint8_t* p = row + std::size_t(k) * m.point_step;
            const Eigen::Vector3f q(float(readValue(p + fx->offset, fx->datatype, swap)),
                                    float(readValue(p + fy->offset, fy->datatype, swap)),
                                    float(readValue(p + fz->offset, fz->datatype, swap)));
            if (!q.allFinite()) {
                ++dropped;
                continue;
            }
            c.points.push_back(q);
            if (fi) c.intensity.push_back(float(readValue(p + fi->offset, fi->datatype, swap)));
            if (ft)
                seconds.push_back(detail::timeValueSeconds(
                    readValue(p + ft->offset, ft->datatype, swap), isInteger(ft->datatype)));
            if (fr) ring_ok = detail::pushRing(c.ring, readValue(p + fr->offset, fr->datatype, swap)) && ring_ok;
        }
    }
    if (!ring_ok) c.ring.clear();
    const std::string time_note = ft ? detail::acceptTimes(seconds, ft->name, stamp,
                                                           detail::kMaxSweepSpan_s, c.time)
                                     : "";
    if (info) {
        info->points_in_message = std::size_t(n);
        info->dropped_nonfinite = dropped;
        info->intensity_field = fi ? fi->name : "";
        info->time_field = ft && c.hasTime() ? ft->name : "";
        info->time_note = time_note;
        info->ring_field = fr && c.hasRing() ? fr->name : "";
    }
    return c;
}

}  // namespace ndtslam::io
