#include "ndtslam/core/point_cloud.hpp"

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/voxel_hash.hpp"

#include <algorithm>

namespace ndtslam {

namespace {
template <typename Keep>
std::size_t filterInPlace(PointCloud& cloud, Keep keep) {
    const bool with_i = cloud.hasIntensity(), with_t = cloud.hasTime(), with_r = cloud.hasRing();
    std::size_t out = 0;
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        if (!keep(cloud.points[i])) continue;
        cloud.points[out] = cloud.points[i];
        if (with_i) cloud.intensity[out] = cloud.intensity[i];
        if (with_t) cloud.time[out] = cloud.time[i];
        if (with_r) cloud.ring[out] = cloud.ring[i];
        ++out;
    }
    const std::size_t dropped = cloud.points.size() - out;
    cloud.points.resize(out);
    if (with_i) cloud.intensity.resize(out);
    if (with_t) cloud.time.resize(out);
    if (with_r) cloud.ring.resize(out);
    return dropped;
}
}  // namespace

std::size_t dropNonFinite(PointCloud& cloud) {
    return filterInPlace(cloud, [](const Eigen::Vector3f& p) { return p.allFinite(); });
}

std::size_t cropRange(PointCloud& cloud, double min_range, double max_range) {
    const double lo = min_range * min_range, hi = max_range * max_range;
    return filterInPlace(cloud, [&](const Eigen::Vector3f& p) {
        const double r2 = p.cast<double>().squaredNorm();
        return r2 >= lo && r2 <= hi;
    });
}

PointCloud voxelDownsample(const PointCloud& cloud, double voxel) {
    if (!(voxel > 0.0)) return cloud;
    const double inv = 1.0 / voxel;
    const bool with_i = cloud.hasIntensity(), with_t = cloud.hasTime();
    VoxelIndexMap map(cloud.size() / 4 + 16);
    std::vector<Eigen::Vector3d> sums;
    std::vector<double> isums, tsums;
    std::vector<int> counts;
    sums.reserve(cloud.size() / 4 + 16);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
        const Eigen::Vector3d p = cloud.points[i].cast<double>();
        Eigen::Array3i c;
        if (!voxelCoords(p, inv, c)) continue;  // non-finite or absurdly far: dropped
        bool inserted = false;
        const std::int32_t idx =
            map.findOrInsert(packVoxel(c.x(), c.y(), c.z()), std::int32_t(sums.size()), inserted);
        if (inserted) {
            sums.push_back(p);
            counts.push_back(1);
            if (with_i) isums.push_back(cloud.intensity[i]);
            if (with_t) tsums.push_back(cloud.time[i]);
        } else {
            sums[idx] += p;
            counts[idx] += 1;
            if (with_i) isums[idx] += cloud.intensity[i];
            if (with_t) tsums[idx] += cloud.time[i];
        }
    }
    PointCloud out;
    out.reserve(sums.size(), with_i, with_t);
    for (std::size_t k = 0; k < sums.size(); ++k) {
        out.points.push_back((sums[k] / counts[k]).cast<float>());
        if (with_i) out.intensity.push_back(float(isums[k] / counts[k]));
        if (with_t) out.time.push_back(float(tsums[k] / counts[k]));
    }
    return out;
}

PointCloud transformed(const PointCloud& cloud, const Eigen::Isometry3d& T) {
    PointCloud out = cloud;
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    for (auto& p : out.points) p = (R * p.cast<double>() + t).cast<float>();
    return out;
}

struct VoxelCentroids::Index {
    VoxelIndexMap map;
};

VoxelCentroids::VoxelCentroids(double voxel, unsigned part, unsigned parts)
    : inv_(1.0 / voxel), part_(part), parts_(std::max(1u, parts)), index_(std::make_unique<Index>()) {}
VoxelCentroids::~VoxelCentroids() = default;

namespace {
// Calls f(key, p) for each point p of cloud moved by T, with its voxel key; skips points
// outside the packable range and, with parts > 1, the voxels of the other parts.
template <class F>
void forEachVoxelPoint(const PointCloud& cloud, const Eigen::Isometry3d& T, double inv, unsigned part,
                       unsigned parts, F&& f) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    for (const auto& q : cloud.points) {
        const Eigen::Vector3d p = R * q.cast<double>() + t;
        Eigen::Array3i c;
        if (!voxelCoords(p, inv, c)) continue;
        const VoxelKey key = packVoxel(c.x(), c.y(), c.z());
        // A multiplicative hash spreads neighbouring voxels over the parts evenly.
        if (parts > 1 && ((key * 0x9E3779B97F4A7C15ull) >> 40) % parts != part) continue;
        f(key, p);
    }
}
}  // namespace

void VoxelCentroids::add(const PointCloud& cloud, const Eigen::Isometry3d& T) {
    forEachVoxelPoint(cloud, T, inv_, part_, parts_, [&](VoxelKey key, const Eigen::Vector3d& p) {
        bool inserted = false;
        const std::int32_t idx = index_->map.findOrInsert(key, std::int32_t(sums_.size()), inserted);
        if (inserted) {
            sums_.push_back(p);
            counts_.push_back(1);
            keys_.push_back(key);
        } else {
            if (counts_[std::size_t(idx)] == 0) --empty_;
            sums_[std::size_t(idx)] += p;
            counts_[std::size_t(idx)] += 1;
        }
    });
}

void VoxelCentroids::remove(const PointCloud& cloud, const Eigen::Isometry3d& T) {
    forEachVoxelPoint(cloud, T, inv_, part_, parts_, [&](VoxelKey key, const Eigen::Vector3d& p) {
        const std::int32_t idx = index_->map.find(key);
        if (idx < 0 || counts_[std::size_t(idx)] <= 0)
            throw Error("VoxelCentroids::remove", "a point that was not added (different cloud or transform)");
        sums_[std::size_t(idx)] -= p;
        if (--counts_[std::size_t(idx)] == 0) {
            sums_[std::size_t(idx)].setZero();  // no rounding residue if the voxel fills again
            ++empty_;
        }
    });
    if (empty_ > 1024 && 2 * empty_ > counts_.size()) compact();
}

void VoxelCentroids::compact() {
    // Rebuilds the table with the occupied voxels in their first-seen order.
    std::vector<Eigen::Vector3d> sums;
    std::vector<int> counts;
    std::vector<VoxelKey> keys;
    sums.reserve(counts_.size() - empty_);
    counts.reserve(counts_.size() - empty_);
    keys.reserve(counts_.size() - empty_);
    auto index = std::make_unique<Index>();
    for (std::size_t k = 0; k < counts_.size(); ++k) {
        if (counts_[k] <= 0) continue;
        bool inserted = false;
        index->map.findOrInsert(keys_[k], std::int32_t(sums.size()), inserted);
        sums.push_back(sums_[k]);
        counts.push_back(counts_[k]);
        keys.push_back(keys_[k]);
    }
    sums_.swap(sums);
    counts_.swap(counts);
    keys_.swap(keys);
    index_ = std::move(index);
    empty_ = 0;
}

std::vector<Eigen::Vector3f> VoxelCentroids::centroids() const {
    std::vector<Eigen::Vector3f> out;
    out.reserve(size());
    for (std::size_t k = 0; k < sums_.size(); ++k)
        if (counts_[k] > 0) out.push_back((sums_[k] / counts_[k]).cast<float>());
    return out;
}

}  // namespace ndtslam
