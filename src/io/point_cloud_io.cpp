// Point-cloud files: KITTI .bin is read here, PCD and PLY by pcd_ply_pcl.cpp (PCL's readers);
// map.pcd is streamed here.
#include "ndtslam/io/point_cloud_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "ndtslam/core/error.hpp"
#include "pcd_ply.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

void checkReadableFile(const std::string& path) {
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw Error(path, "no such file");
    if (fs::is_directory(status)) throw Error(path, "is a directory, expected a point-cloud file");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(path, "cannot open for reading");
    const std::uintmax_t size = fs::file_size(path, ec);
    if (size == 0) throw Error(path, "empty file");
    // 4 GiB: 268 million KITTI records, far more than a scan or a city's map; a larger file
    // (a sparse one, or the wrong file) is refused before anything is read or allocated.
    constexpr std::uintmax_t kMaxBytes = std::uintmax_t(4) << 30;
    if (size > kMaxBytes)
        throw Error(path, std::to_string(size >> 20) + " MiB: larger than a point-cloud file may be (4096 MiB); not read");
}


PointCloud readKittiBin(const std::string& path, int stride, ReadInfo& info) {
    std::ifstream f(path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::size_t size = bytes.size();
    if (stride == 0) {
        const bool by16 = size % 16 == 0, by12 = size % 12 == 0;
        if (by16 && !by12) stride = 16;
        else if (by12 && !by16) stride = 12;
        else if (by12 && by16) {
            // Both fit: with a 16-byte stride the 4th float is intensity (finite, >= 0, small);
            // in a 12-byte file it would be coordinates of other points, often negative.
            std::size_t bad = 0, n = size / 16;
            for (std::size_t i = 0; i < n; ++i) {
                float v;
                std::memcpy(&v, bytes.data() + i * 16 + 12, 4);
                if (!std::isfinite(v) || v < 0.0f || v > 65535.0f) ++bad;
            }
            stride = bad == 0 ? 16 : 12;
        } else {
            throw Error(path, "size " + std::to_string(size) +
                                  " bytes is not a whole number of 12- or 16-byte KITTI records "
                                  "(truncated?)");
        }
    } else if (stride != 12 && stride != 16) {
        throw Error(path, "KITTI stride must be 12 or 16 bytes, got " + std::to_string(stride));
    }
    if (size % std::size_t(stride) != 0)
        throw Error(path, "size " + std::to_string(size) + " bytes is not a multiple of the " +
                              std::to_string(stride) + "-byte record (truncated?)");
    const std::size_t n = size / std::size_t(stride);
    PointCloud cloud;
    cloud.reserve(n, stride == 16);
    for (std::size_t i = 0; i < n; ++i) {
        float v[4] = {0, 0, 0, 0};
        std::memcpy(v, bytes.data() + i * std::size_t(stride), std::size_t(stride));
        cloud.points.emplace_back(v[0], v[1], v[2]);
        if (stride == 16) cloud.intensity.push_back(v[3]);
    }
    info.format = "kitti-bin";
    info.kitti_stride = stride;
    info.points_in_file = n;
    return cloud;
}


}  // namespace


PointCloud readPointCloud(const std::string& path, const ReadOptions& options, ReadInfo* info) {
    const std::string ext = lowerExtension(path);
    if (ext != ".pcd" && ext != ".ply" && ext != ".bin")
        throw Error(path, "unknown point-cloud extension '" + ext + "' (expected .pcd, .ply, .bin)");
    checkReadableFile(path);
    ReadInfo local;
    PointCloud cloud;
    if (ext == ".pcd") cloud = readPcd(path, options.stamp, local);
    else if (ext == ".ply") cloud = readPly(path, options.stamp, local);
    else cloud = readKittiBin(path, options.kitti_stride, local);
    local.dropped_nonfinite = dropNonFinite(cloud);
    if (cloud.empty() && !options.allow_empty) throw Error(path, "contains no finite points");
    if (info) *info = local;
    return cloud;
}

namespace {
// Fixed-width counts, so that the header can be rewritten in place once the count is known.
std::string streamPcdHeader(std::size_t n) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                  "TYPE F F F\nCOUNT 1 1 1\nWIDTH %015zu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                  "POINTS %015zu\nDATA binary\n",
                  n, n);
    return buf;
}
}  // namespace

PcdStreamWriter::PcdStreamWriter(const std::string& path) : path_(path), tmp_(path + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (!file_) throw Error(path, "cannot write (folder missing or not writable)");
    const std::string h = streamPcdHeader(0);
    if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) throw Error(path, "cannot write");
}

PcdStreamWriter::~PcdStreamWriter() {
    if (file_) {
        std::fclose(file_);
        std::remove(tmp_.c_str());
    }
}

void PcdStreamWriter::append(const std::vector<Eigen::Vector3f>& points) {
    if (!file_) throw Error(path_, "already finished");
    for (const auto& p : points)
        if (std::fwrite(p.data(), sizeof(float), 3, file_) != 3) throw Error(path_, "cannot write (disk full?)");
    count_ += points.size();
}

std::size_t PcdStreamWriter::finish() {
    if (!file_) throw Error(path_, "already finished");
    const std::string h = streamPcdHeader(count_);
    const bool ok = std::fseek(file_, 0, SEEK_SET) == 0 && std::fwrite(h.data(), 1, h.size(), file_) == h.size();
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) {
        std::remove(tmp_.c_str());
        throw Error(path_, "cannot write (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) {
        std::remove(tmp_.c_str());
        throw Error(path_, "cannot move into place");
    }
    return count_;
}

}  // namespace ndtslam::io
