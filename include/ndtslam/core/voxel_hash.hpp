#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

namespace ndtslam {

// Integer voxel coordinates packed into 63 bits (21 bits a signed axis, +-1,048,575 voxels).
using VoxelKey = std::uint64_t;
constexpr std::int64_t kVoxelAxisLimit = (1 << 20) - 1;
constexpr VoxelKey kEmptyVoxelKey = ~VoxelKey(0);

inline VoxelKey packVoxel(std::int64_t x, std::int64_t y, std::int64_t z) {
    const std::uint64_t m = (1u << 21) - 1;
    return ((std::uint64_t(x) & m) << 42) | ((std::uint64_t(y) & m) << 21) | (std::uint64_t(z) & m);
}

// Voxel coordinates of p at inverse edge length inv_res; false when outside the packable range.
inline bool voxelCoords(const Eigen::Vector3d& p, double inv_res, Eigen::Array3i& c) {
    const double x = std::floor(p.x() * inv_res), y = std::floor(p.y() * inv_res),
                 z = std::floor(p.z() * inv_res);
    const double lim = double(kVoxelAxisLimit);
    if (!(std::abs(x) < lim && std::abs(y) < lim && std::abs(z) < lim)) return false;  // NaN too
    c = Eigen::Array3i(int(x), int(y), int(z));
    return true;
}

// Open-addressing hash map VoxelKey -> dense index (linear probing, power-of-two capacity).
// Faster than std::unordered_map for the lookup-heavy NDT inner loop, and deterministic.
class VoxelIndexMap {
public:
    explicit VoxelIndexMap(std::size_t expected = 1024) { rehash(expected * 2); }

    // Index of key, inserting `next_index` if absent; `inserted` tells which happened.
    std::int32_t findOrInsert(VoxelKey key, std::int32_t next_index, bool& inserted) {
        if ((size_ + 1) * 2 > keys_.size()) rehash(keys_.size() * 2);
        std::size_t i = slot(key);
        while (true) {
            if (keys_[i] == key) {
                inserted = false;
                return values_[i];
            }
            if (keys_[i] == kEmptyVoxelKey) {
                keys_[i] = key;
                values_[i] = next_index;
                ++size_;
                inserted = true;
                return next_index;
            }
            i = (i + 1) & mask_;
        }
    }

    // Index of key or -1.
    std::int32_t find(VoxelKey key) const {
        std::size_t i = slot(key);
        while (true) {
            const VoxelKey k = keys_[i];
            if (k == key) return values_[i];
            if (k == kEmptyVoxelKey) return -1;
            i = (i + 1) & mask_;
        }
    }

    std::size_t size() const { return size_; }

private:
    std::size_t slot(VoxelKey key) const {
        return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_) & mask_;
    }
    void rehash(std::size_t capacity) {
        std::size_t cap = 16;
        int bits = 4;
        while (cap < capacity) {
            cap <<= 1;
            ++bits;
        }
        std::vector<VoxelKey> old_keys(cap, kEmptyVoxelKey);
        std::vector<std::int32_t> old_values(cap, -1);
        old_keys.swap(keys_);
        old_values.swap(values_);
        mask_ = cap - 1;
        shift_ = 64 - bits;
        size_ = 0;
        for (std::size_t j = 0; j < old_keys.size(); ++j) {
            if (old_keys[j] == kEmptyVoxelKey) continue;
            bool ins = false;
            findOrInsert(old_keys[j], old_values[j], ins);
        }
    }

    std::vector<VoxelKey> keys_;
    std::vector<std::int32_t> values_;
    std::size_t mask_ = 0;
    int shift_ = 60;
    std::size_t size_ = 0;
};

}  // namespace ndtslam
