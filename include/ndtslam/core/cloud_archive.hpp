#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ndtslam/core/point_cloud.hpp"

namespace ndtslam {

// Old keyframe clouds, kept compact so that a long drive's memory stays bounded: positions
// only, quantized to int16 per axis with one scale per cloud (|coordinate| / 32767: 3 mm at
// 100 m range), 6 bytes a point instead of 12-20. In memory, or, with a folder, appended to an
// anonymous file there (unlinked at once: nothing is left behind, even after a crash) and read
// back on demand, so that memory does not grow with the drive at all.
class CloudArchive {
public:
    // folder empty: in memory. Throws Error when the file cannot be created.
    explicit CloudArchive(const std::string& folder = {});
    ~CloudArchive();
    CloudArchive(const CloudArchive&) = delete;
    CloudArchive& operator=(const CloudArchive&) = delete;

    // Stores a cloud (sensor frame, positions only); returns its id (0, 1, ...).
    std::size_t put(const PointCloud& cloud);
    // The cloud with that id, positions within scale/2 of the stored ones.
    PointCloud get(std::size_t id) const;
    std::size_t size() const { return entries_.size(); }
    // Bytes held in memory (the entries' table, plus the data when not in a file).
    std::size_t memoryBytes() const;
    bool onDisk() const { return file_ != nullptr; }

private:
    struct Entry {
        float scale = 0.f;
        std::size_t count = 0;
        std::uint64_t offset = 0;  // in file_ or data_, in int16 units
    };
    std::vector<Entry> entries_;
    std::vector<std::int16_t> data_;
    std::FILE* file_ = nullptr;
    std::string folder_;
    std::uint64_t file_units_ = 0;
};

}  // namespace ndtslam
