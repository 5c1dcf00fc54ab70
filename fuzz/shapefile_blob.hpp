#pragma once
// One fuzz input holds a whole Shapefile: the .shp, .shx, .dbf and .prj that GDAL reads together.
// Layout: four little-endian uint32 sizes, then the four files' bytes in that order. A size
// larger than what is left takes what is left, so every input unpacks.
#include <array>
#include <cstdint>
#include <cstring>
#include <string>

namespace ndtslam::fuzz {

inline constexpr std::array<const char*, 4> kShapefileParts = {".shp", ".shx", ".dbf", ".prj"};

inline std::array<std::string, 4> unpackShapefile(const std::uint8_t* data, std::size_t size) {
    std::array<std::string, 4> parts;
    if (size < 16) return parts;
    std::size_t at = 16;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        std::uint32_t n = 0;
        for (int b = 3; b >= 0; --b) n = (n << 8) | data[4 * i + b];
        const std::size_t take = std::min<std::size_t>(n, size - at);
        parts[i].assign(reinterpret_cast<const char*>(data) + at, take);
        at += take;
    }
    return parts;
}

inline std::string packShapefile(const std::array<std::string, 4>& parts) {
    std::string blob;
    for (const std::string& p : parts)
        for (int b = 0; b < 4; ++b) blob.push_back(static_cast<char>((p.size() >> (8 * b)) & 0xff));
    for (const std::string& p : parts) blob += p;
    return blob;
}

}  // namespace ndtslam::fuzz
