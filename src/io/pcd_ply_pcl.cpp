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

// Our own pass over the PCD header and, for ascii data, the data lines, before PCL sees the
// file: PCL's readHeader allocates WIDTH x HEIGHT x point size bytes whatever the file holds (a
// 200-byte file declaring 4e9 points ends in std::bad_alloc), and its ascii reader turns
// unparsable numbers into values silently.
void checkPcd(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string line, data;
    std::uintmax_t width = 0, height = 1, points = 0, point_bytes = 0, values = 0;
    std::vector<std::uintmax_t> sizes, counts;
    std::vector<std::string> fields, types;
    bool have_width = false;
    while (data.empty() && std::getline(f, line)) {
        std::istringstream ss(line);
        std::string key;
        ss >> key;
        // PCL's parser tolerates lines it does not know and then mis-reads the data (fuzzing
        // found heap corruption behind such headers): only the PCD v0.7 keys pass.
        if (key.empty() || key[0] == '#' || key == "VERSION" || key == "VIEWPOINT") continue;
        if (key == "FIELDS" || key == "TYPE") {
            std::string t;
            while (ss >> t) (key == "FIELDS" ? fields : types).push_back(t);
            continue;
        }
        if (key != "WIDTH" && key != "HEIGHT" && key != "POINTS" && key != "SIZE" && key != "COUNT" && key != "DATA")
            throw Error(path, "not a valid PCD file (unknown header line '" + line.substr(0, 60) + "')");
        have_width = have_width || key == "WIDTH";
        auto numbers = [&](std::vector<std::uintmax_t>& out) {
            long double x = 0;
            while (ss >> x) {
                if (!(x >= 0) || x > 1e15L) throw Error(path, "invalid header line '" + line + "'");
                out.push_back(std::uintmax_t(x));
            }
        };
        std::vector<std::uintmax_t> v;
        if (key == "WIDTH") numbers(v), width = v.empty() ? 0 : v[0];
        else if (key == "HEIGHT") numbers(v), height = v.empty() ? 0 : v[0];
        else if (key == "POINTS") numbers(v), points = v.empty() ? 0 : v[0];
        else if (key == "SIZE") numbers(sizes);
        else if (key == "COUNT") numbers(counts);
        else if (key == "DATA") ss >> data;
    }
    if (data.empty()) throw Error(path, "not a valid PCD file (no DATA line)");
    if (data != "ascii" && data != "binary" && data != "binary_compressed")
        throw Error(path, "not a valid PCD file (DATA '" + data + "', expected ascii, binary or binary_compressed)");
    if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
        (!counts.empty() && counts.size() != fields.size()))
        throw Error(path, "not a valid PCD file (FIELDS, SIZE, TYPE and COUNT disagree in length)");
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::uintmax_t z = sizes[i];
        const std::string& t = types[i];
        if ((z != 1 && z != 2 && z != 4 && z != 8) || (t != "I" && t != "U" && t != "F") || (t == "F" && z < 4) ||
            (!counts.empty() && (counts[i] < 1 || counts[i] > 1000000)))
            throw Error(path, "not a valid PCD file (field '" + fields[i] + "' has SIZE " + std::to_string(z) +
                                  " TYPE " + t + ")");
    }
    if (!have_width || width == 0 || height == 0 || (points != 0 && points != width * height))
        throw Error(path, "not a valid PCD file (WIDTH x HEIGHT must be positive and equal POINTS)");
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        const std::uintmax_t c = i < counts.size() ? counts[i] : 1;
        point_bytes += sizes[i] * c;
        values += c;
    }
    const std::uintmax_t n = std::max(points, width * height);
    const std::uintmax_t file_size = fs::file_size(path);
    // Every point takes at least point_bytes (binary) or two characters a value (ascii).
    const std::uintmax_t min_bytes = data == "ascii" ? 2 * std::max<std::uintmax_t>(values, 1) : point_bytes;
    if (data != "binary_compressed" && min_bytes > 0 && n > file_size / min_bytes)
        throw Error(path, "header declares " + std::to_string(n) + " points, more than the " +
                              std::to_string(file_size) + "-byte file can hold");
    if (data == "binary_compressed" && n * point_bytes > 100 * file_size + (1u << 20))
        throw Error(path, "header declares " + std::to_string(n) + " points, more than the compressed " +
                              std::to_string(file_size) + "-byte file can expand to");
    if (data != "ascii") return;
    std::size_t row = 0;
    while (std::getline(f, line)) {
        ++row;
        std::istringstream ss(line);
        std::string tok;
        std::uintmax_t k = 0;
        while (ss >> tok) {
            char* end = nullptr;
            std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0')
                throw Error(path, "data line " + std::to_string(row) + ": '" + tok + "' is not a number");
            ++k;
        }
        if (k != 0 && k != values)
            throw Error(path, "data line " + std::to_string(row) + " has " + std::to_string(k) + " values, the header says " +
                                  std::to_string(values));
    }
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

// PCL's PLY parser reads past the end of a short file and trusts its header (found by
// fuzzing: uninitialised reads, then heap corruption): the header is checked here first.
// Accepted: "ply", one "format ascii|binary_little_endian|binary_big_endian 1.0", comments,
// elements with scalar properties of the PLY types (lists only after the vertex element),
// "end_header"; the vertex element needs x, y and z; binary data must be as long as declared.
namespace {

void checkPly(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string line;
    if (!std::getline(f, line) || (line != "ply" && line != "ply\r"))
        throw Error(path, "not a PLY file (missing 'ply' magic)");
    static const std::map<std::string, int> sizes = {
        {"char", 1}, {"uchar", 1}, {"int8", 1}, {"uint8", 1}, {"short", 2}, {"ushort", 2}, {"int16", 2},
        {"uint16", 2}, {"int", 4}, {"uint", 4}, {"int32", 4}, {"uint32", 4}, {"float", 4}, {"float32", 4},
        {"double", 8}, {"float64", 8}};
    std::string format, element;
    std::uintmax_t vertices = 0, vertex_bytes = 0;
    bool in_vertex = false, seen_vertex = false, ended = false, has_list_before = false;
    int xyz = 0, lines = 0;
    while (std::getline(f, line)) {
        if (++lines > 10000) throw Error(path, "PLY header too long (no end_header)");
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream ss(line);
        std::string key;
        ss >> key;
        if (key == "comment" || key == "obj_info" || key.empty()) continue;
        if (key == "end_header") {
            ended = true;
            break;
        }
        if (key == "format") {
            std::string version;
            ss >> format >> version;
            if ((format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") || version != "1.0")
                throw Error(path, "PLY header: unknown format '" + line + "'");
        } else if (key == "element") {
            long double n = -1;
            ss >> element >> n;
            if (ss.fail() || !(n >= 0) || n > 1e9) throw Error(path, "PLY header: bad element line '" + line + "'");
            in_vertex = element == "vertex";
            if (in_vertex) {
                if (seen_vertex) throw Error(path, "PLY header: two vertex elements");
                seen_vertex = true;
                vertices = std::uintmax_t(n);
            }
        } else if (key == "property") {
            if (element.empty()) throw Error(path, "PLY header: property before any element");
            std::string type, name;
            ss >> type;
            if (type == "list") {
                std::string count_type, item_type;
                ss >> count_type >> item_type >> name;
                if (!sizes.count(count_type) || !sizes.count(item_type))
                    throw Error(path, "PLY header: bad list property '" + line + "'");
                if (in_vertex) throw Error(path, "PLY header: list properties on vertices are not supported");
                if (!seen_vertex) has_list_before = true;
                continue;
            }
            ss >> name;
            if (!sizes.count(type) || name.empty()) throw Error(path, "PLY header: bad property '" + line + "'");
            if (in_vertex) {
                vertex_bytes += std::uintmax_t(sizes.at(type));
                if (name == "x" || name == "y" || name == "z") ++xyz;
            }
        } else {
            throw Error(path, "PLY header: unknown line '" + line + "'");
        }
    }
    if (!ended) throw Error(path, "truncated PLY header (no end_header)");
    if (format.empty()) throw Error(path, "PLY header without a format line");
    if (!seen_vertex || xyz != 3) throw Error(path, "PLY file without a vertex element with x, y and z");
    if (vertices == 0) throw Error(path, "contains no points");
    if (has_list_before) throw Error(path, "PLY elements with lists before the vertices are not supported");
    if (format != "ascii") {
        const std::uintmax_t at = std::uintmax_t(f.tellg()), size = fs::file_size(path);
        if (size < at || size - at < vertices * vertex_bytes)
            throw Error(path, "truncated: header declares " + std::to_string(vertices) + " points (" +
                                  std::to_string(vertices * vertex_bytes) + " bytes) but the file holds " +
                                  std::to_string(size < at ? 0 : size - at) + " bytes of data");
    }
}

}  // namespace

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
