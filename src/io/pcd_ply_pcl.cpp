// PCD and PLY through PCL's io (the field's reference readers). With bench/, the only place
// allowed to include PCL headers.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "pcd_ply.hpp"
#include "point_fields.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

namespace {

// Reads one scalar of a PCL field as double.
double fieldValue(const std::uint8_t* p, std::uint8_t datatype) {
    switch (datatype) {
        case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
        case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
        case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
        default: return std::numeric_limits<double>::quiet_NaN();
    }
}

std::size_t fieldSize(std::uint8_t datatype) {
    switch (datatype) {
        case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: return 1;
        case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: return 2;
        case pcl::PCLPointField::INT32: case pcl::PCLPointField::UINT32:
        case pcl::PCLPointField::FLOAT32: return 4;
        case pcl::PCLPointField::FLOAT64: return 8;
        default: return 0;
    }
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& blob,
                                    const std::vector<std::string>& names) {
    for (const std::string& name : names)
        for (const auto& f : blob.fields)
            if (f.name == name) return &f;
    return nullptr;
}

bool isIntegerField(std::uint8_t datatype) {
    return datatype != pcl::PCLPointField::FLOAT32 && datatype != pcl::PCLPointField::FLOAT64;
}

PointCloud fromBlob(const std::string& path, const pcl::PCLPointCloud2& blob, double stamp,
                    ReadInfo& info) {
    const pcl::PCLPointField* fx = findField(blob, {"x"});
    const pcl::PCLPointField* fy = findField(blob, {"y"});
    const pcl::PCLPointField* fz = findField(blob, {"z"});
    if (!fx || !fy || !fz) throw Error(path, "has no x, y, z fields");
    const pcl::PCLPointField* fi =
        findField(blob, detail::intensityFieldNames());
    const pcl::PCLPointField* ft = findField(blob, detail::timeFieldNames());
    const pcl::PCLPointField* fr = findField(blob, detail::ringFieldNames());
    const std::size_t n = std::size_t(blob.width) * blob.height;
    const std::size_t step = blob.point_step;
    if (n == 0) throw Error(path, "contains no points");
    if (step == 0 || blob.data.size() < n * step)
        throw Error(path, "truncated: header declares " + std::to_string(n) +
                              " points but the data holds fewer");
    for (const pcl::PCLPointField* f : {fx, fy, fz, fi, ft, fr}) {
        if (f && (fieldSize(f->datatype) == 0 || f->offset + fieldSize(f->datatype) > step))
            throw Error(path, "field '" + f->name + "' has an invalid type or offset");
    }
    PointCloud cloud;
    cloud.reserve(n, fi != nullptr);
    std::vector<double> seconds;
    if (ft) seconds.reserve(n);
    if (fr) cloud.ring.reserve(n);
    bool ring_ok = true;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* base = blob.data.data() + i * step;
        cloud.points.emplace_back(float(fieldValue(base + fx->offset, fx->datatype)),
                                  float(fieldValue(base + fy->offset, fy->datatype)),
                                  float(fieldValue(base + fz->offset, fz->datatype)));
        if (fi) cloud.intensity.push_back(float(fieldValue(base + fi->offset, fi->datatype)));
        if (ft)
            seconds.push_back(detail::timeValueSeconds(fieldValue(base + ft->offset, ft->datatype),
                                                       isIntegerField(ft->datatype)));
        if (fr) ring_ok = detail::pushRing(cloud.ring, fieldValue(base + fr->offset, fr->datatype)) && ring_ok;
    }
    if (!ring_ok) cloud.ring.clear();
    if (ft) {
        info.time_note =
            detail::acceptTimes(seconds, ft->name, stamp, detail::kMaxSweepSpan_s, cloud.time);
        if (cloud.hasTime()) info.time_field = ft->name;
    }
    if (fr && cloud.hasRing()) info.ring_field = fr->name;
    info.points_in_file = n;
    return cloud;
}

}  // namespace

PointCloud readPcd(const std::string& path, double stamp, ReadInfo& info) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // one line through Error instead
    checkPcd(path);
    pcl::PCLPointCloud2 blob;
    pcl::PCDReader reader;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    int header = -1;
    try {  // PCL's header parser throws std::out_of_range on some malformed headers (fuzzing found it)
        header = reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx);
    } catch (const std::exception& e) {
        throw Error(path, std::string("not a valid PCD file (malformed header: ") + e.what() + ")");
    }
    if (header < 0) throw Error(path, "not a valid PCD file (unreadable header)");
    if (blob.fields.empty() || blob.point_step == 0 || data_idx == 0 || data_type < 0 ||
        data_type > 2)
        throw Error(path, "not a valid PCD file (no FIELDS/SIZE/DATA header)");
    if (std::uintmax_t(blob.width) * blob.height == 0) throw Error(path, "contains no points");
    // PCL maps binary data without checking the file is long enough (it crashes on a truncated
    // file): check the declared sizes against the file first.
    const std::uintmax_t file_size = fs::file_size(path);
    const std::uintmax_t declared = std::uintmax_t(blob.width) * blob.height * blob.point_step;
    if (data_type == 1 && file_size < std::uintmax_t(data_idx) + declared)
        throw Error(path, "truncated: header declares " + std::to_string(blob.width * blob.height) +
                              " points (" + std::to_string(declared) + " bytes) but the file holds " +
                              std::to_string(file_size - std::min<std::uintmax_t>(file_size, data_idx)) +
                              " bytes of data");
    if (data_type == 2) {
        std::uint32_t sizes[2] = {0, 0};  // compressed, uncompressed
        std::ifstream f(path, std::ios::binary);
        f.seekg(std::streamoff(data_idx));
        if (!f.read(reinterpret_cast<char*>(sizes), sizeof sizes))
            throw Error(path, "truncated: binary_compressed data has no size header");
        if (std::uintmax_t(data_idx) + 8 + sizes[0] > file_size)
            throw Error(path, "truncated: compressed data of " + std::to_string(sizes[0]) +
                                  " bytes declared, file is shorter");
        if (sizes[1] != declared)
            throw Error(path, "corrupt: uncompressed size " + std::to_string(sizes[1]) +
                                  " does not match the header's " + std::to_string(declared) + " bytes");
    }
    int rc = -1;
    try {
        rc = reader.read(path, blob);
    } catch (const std::exception& e) {
        throw Error(path, std::string("corrupt PCD data (") + e.what() + ")");
    }
    if (rc < 0) throw Error(path, "corrupt or truncated PCD data");
    info.format = "pcd";
    return fromBlob(path, blob, stamp, info);
}

PointCloud readPly(const std::string& path, double stamp, ReadInfo& info) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    checkPly(path);
    pcl::PCLPointCloud2 blob;
    pcl::PLYReader reader;
    int rc = -1;
    try {
        rc = reader.read(path, blob);
    } catch (const std::exception& e) {
        throw Error(path, std::string("corrupt PLY data (") + e.what() + ")");
    }
    if (rc < 0) throw Error(path, "corrupt or truncated PLY data");
    info.format = "ply";
    return fromBlob(path, blob, stamp, info);
}

void writePcd(const std::string& path, const PointCloud& cloud, PcdFormat format) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    pcl::PCLPointCloud2 blob;
    const bool with_i = cloud.hasIntensity();
    blob.height = 1;
    blob.width = std::uint32_t(cloud.size());
    const char* names[] = {"x", "y", "z", "intensity"};
    const int nfields = with_i ? 4 : 3;
    for (int k = 0; k < nfields; ++k) {
        pcl::PCLPointField f;
        f.name = names[k];
        f.offset = std::uint32_t(4 * k);
        f.datatype = pcl::PCLPointField::FLOAT32;
        f.count = 1;
        blob.fields.push_back(f);
    }
    blob.point_step = std::uint32_t(4 * nfields);
    blob.row_step = blob.point_step * blob.width;
    blob.is_dense = true;
    blob.data.resize(std::size_t(blob.row_step));
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        std::uint8_t* dst = blob.data.data() + i * blob.point_step;
        std::memcpy(dst, cloud.points[i].data(), 12);
        if (with_i) std::memcpy(dst + 12, &cloud.intensity[i], 4);
    }
    const std::string tmp = path + ".tmp";
    pcl::PCDWriter writer;
    int rc = 0;
    try {
        switch (format) {
            case PcdFormat::Ascii:
                rc = writer.writeASCII(tmp, blob, Eigen::Vector4f::Zero(),
                                       Eigen::Quaternionf::Identity(), 9);
                break;
            case PcdFormat::Binary: rc = writer.writeBinary(tmp, blob); break;
            case PcdFormat::BinaryCompressed: rc = writer.writeBinaryCompressed(tmp, blob); break;
        }
    } catch (const std::exception&) {
        rc = -1;
    }
    std::error_code ec;
    if (rc < 0) {
        fs::remove(tmp, ec);
        throw Error(path, "cannot write PCD file");
    }
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(path, "cannot move the written file into place: " + ec.message());
    }
}


bool pcdPlySupported() { return true; }

}  // namespace ndtslam::io
