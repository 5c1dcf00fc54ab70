// Header checks of PCD and PLY files before PCL's readers see them: they need no PCL.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "pcd_ply.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

namespace {

// The keys of a PCD v0.7 header that matter here.
struct PcdHeader {
    std::uintmax_t width = 0, height = 1, points = 0;
    std::vector<std::uintmax_t> sizes, counts;
    std::vector<std::string> fields, types;
    std::string data;
    bool have_width = false;
    std::uintmax_t pointBytes() const;
    std::uintmax_t values() const;  // numbers per point
};

std::uintmax_t PcdHeader::pointBytes() const {
    std::uintmax_t bytes = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) bytes += sizes[i] * (i < counts.size() ? counts[i] : 1);
    return bytes;
}

std::uintmax_t PcdHeader::values() const {
    std::uintmax_t v = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) v += i < counts.size() ? counts[i] : 1;
    return v;
}

// Reads header lines up to DATA. PCL's parser tolerates lines it does not know and then
// mis-reads the data (fuzzing found heap corruption behind such headers): only the PCD v0.7
// keys pass.
PcdHeader readPcdHeader(std::istream& f, const std::string& path) {
    PcdHeader h;
    std::string line;
    while (h.data.empty() && std::getline(f, line)) {
        std::istringstream ss(line);
        std::string key;
        ss >> key;
        if (key.empty() || key[0] == '#' || key == "VERSION" || key == "VIEWPOINT") continue;
        if (key == "FIELDS" || key == "TYPE") {
            for (std::string t; ss >> t;) (key == "FIELDS" ? h.fields : h.types).push_back(t);
            continue;
        }
        if (key != "WIDTH" && key != "HEIGHT" && key != "POINTS" && key != "SIZE" && key != "COUNT" && key != "DATA")
            throw Error(path, "not a valid PCD file (unknown header line '" + line.substr(0, 60) + "')");
        h.have_width = h.have_width || key == "WIDTH";
        std::vector<std::uintmax_t> v;
        for (long double x = 0; key != "DATA" && ss >> x;) {
            if (!(x >= 0) || x > 1e15L) throw Error(path, "invalid header line '" + line + "'");
            v.push_back(std::uintmax_t(x));
        }
        if (key == "WIDTH") h.width = v.empty() ? 0 : v[0];
        else if (key == "HEIGHT") h.height = v.empty() ? 0 : v[0];
        else if (key == "POINTS") h.points = v.empty() ? 0 : v[0];
        else if (key == "SIZE") h.sizes.insert(h.sizes.end(), v.begin(), v.end());
        else if (key == "COUNT") h.counts.insert(h.counts.end(), v.begin(), v.end());
        else ss >> h.data;
    }
    return h;
}

void checkPcdFields(const PcdHeader& h, const std::string& path) {
    if (h.data.empty()) throw Error(path, "not a valid PCD file (no DATA line)");
    if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        throw Error(path, "not a valid PCD file (DATA '" + h.data + "', expected ascii, binary or binary_compressed)");
    if (h.fields.empty() || h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() ||
        (!h.counts.empty() && h.counts.size() != h.fields.size()))
        throw Error(path, "not a valid PCD file (FIELDS, SIZE, TYPE and COUNT disagree in length)");
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
        const std::uintmax_t z = h.sizes[i];
        const std::string& t = h.types[i];
        if ((z != 1 && z != 2 && z != 4 && z != 8) || (t != "I" && t != "U" && t != "F") || (t == "F" && z < 4) ||
            (!h.counts.empty() && (h.counts[i] < 1 || h.counts[i] > 1000000)))
            throw Error(path, "not a valid PCD file (field '" + h.fields[i] + "' has SIZE " + std::to_string(z) +
                                  " TYPE " + t + ")");
    }
    if (!h.have_width || h.width == 0 || h.height == 0 || (h.points != 0 && h.points != h.width * h.height))
        throw Error(path, "not a valid PCD file (WIDTH x HEIGHT must be positive and equal POINTS)");
}

// Every point takes at least its bytes (binary) or two characters a value (ascii).
void checkPcdSize(const PcdHeader& h, const std::string& path) {
    const std::uintmax_t n = std::max(h.points, h.width * h.height), point_bytes = h.pointBytes();
    const std::uintmax_t file_size = fs::file_size(path);
    const std::uintmax_t min_bytes = h.data == "ascii" ? 2 * std::max<std::uintmax_t>(h.values(), 1) : point_bytes;
    if (h.data != "binary_compressed" && min_bytes > 0 && n > file_size / min_bytes)
        throw Error(path, "header declares " + std::to_string(n) + " points, more than the " +
                              std::to_string(file_size) + "-byte file can hold");
    if (h.data == "binary_compressed" && n * point_bytes > 100 * file_size + (1u << 20))
        throw Error(path, "header declares " + std::to_string(n) + " points, more than the compressed " +
                              std::to_string(file_size) + "-byte file can expand to");
}

void checkPcdAscii(std::istream& f, const PcdHeader& h, const std::string& path) {
    std::string line;
    const std::uintmax_t values = h.values();
    for (std::size_t row = 1; std::getline(f, line); ++row) {
        std::istringstream ss(line);
        std::uintmax_t k = 0;
        for (std::string tok; ss >> tok; ++k) {
            char* end = nullptr;
            std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0')
                throw Error(path, "data line " + std::to_string(row) + ": '" + tok + "' is not a number");
        }
        if (k != 0 && k != values)
            throw Error(path, "data line " + std::to_string(row) + " has " + std::to_string(k) +
                                  " values, the header says " + std::to_string(values));
    }
}

}  // namespace

// Our own pass over the PCD header and, for ascii data, the data lines, before PCL sees the
// file: PCL's readHeader allocates WIDTH x HEIGHT x point size bytes whatever the file holds (a
// 200-byte file declaring 4e9 points ends in std::bad_alloc), and its ascii reader turns
// unparsable numbers into values silently.
void checkPcd(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    const PcdHeader h = readPcdHeader(f, path);
    checkPcdFields(h, path);
    checkPcdSize(h, path);
    if (h.data == "ascii") checkPcdAscii(f, h, path);
}

// PCL's PLY parser reads past the end of a short file and trusts its header (found by
// fuzzing: uninitialised reads, then heap corruption): the header is checked here first.
// Accepted: "ply", one "format ascii|binary_little_endian|binary_big_endian 1.0", comments,
// elements with scalar properties of the PLY types (lists only after the vertex element),
// "end_header"; the vertex element needs x, y and z; binary data must be as long as declared.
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

}  // namespace ndtslam::io
