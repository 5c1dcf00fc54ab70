#include "ndtslam/core/cloud_archive.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"

namespace ndtslam {

CloudArchive::CloudArchive(const std::string& folder) : folder_(folder) {
    if (folder.empty()) return;
    std::string pattern = folder + "/.keyframes.XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back('\0');
    const int fd = ::mkstemp(name.data());
    if (fd < 0) throw Error(folder, "cannot create the keyframe archive file");
    ::unlink(name.data());  // anonymous from now on
    file_ = ::fdopen(fd, "w+b");
    if (!file_) {
        ::close(fd);
        throw Error(folder, "cannot open the keyframe archive file");
    }
}

CloudArchive::~CloudArchive() {
    if (file_) std::fclose(file_);
}

std::size_t CloudArchive::put(const PointCloud& cloud) {
    float maxabs = 0.f;
    for (const auto& p : cloud.points) maxabs = std::max(maxabs, p.cwiseAbs().maxCoeff());
    Entry e;
    e.scale = maxabs > 0.f ? maxabs / 32767.f : 1.f;
    e.count = cloud.size();
    std::vector<std::int16_t> q(3 * cloud.size());
    const float inv = 1.f / e.scale;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        for (int a = 0; a < 3; ++a)
            q[3 * i + std::size_t(a)] =
                std::int16_t(std::clamp(std::lround(cloud.points[i][a] * inv), -32767L, 32767L));
    if (q.empty()) {  // an empty cloud: nothing to store (and no null pointer to fwrite)
        e.offset = file_ ? file_units_ : data_.size();
    } else if (file_) {
        e.offset = file_units_;
        if (std::fseek(file_, 0, SEEK_END) != 0 ||
            std::fwrite(q.data(), sizeof(std::int16_t), q.size(), file_) != q.size())
            throw Error(folder_, "cannot write the keyframe archive (disk full?)");
        file_units_ += q.size();
    } else {
        e.offset = data_.size();
        data_.insert(data_.end(), q.begin(), q.end());
    }
    entries_.push_back(e);
    return entries_.size() - 1;
}

PointCloud CloudArchive::get(std::size_t id) const {
    const Entry& e = entries_.at(id);
    std::vector<std::int16_t> file_q;
    const std::int16_t* q = nullptr;
    if (e.count == 0) return PointCloud{};
    if (file_) {
        file_q.resize(3 * e.count);
        if (std::fflush(file_) != 0 ||
            std::fseek(file_, long(e.offset * sizeof(std::int16_t)), SEEK_SET) != 0 ||
            std::fread(file_q.data(), sizeof(std::int16_t), file_q.size(), file_) != file_q.size())
            throw Error(folder_, "cannot read back the keyframe archive");
        q = file_q.data();
    } else {
        q = data_.data() + e.offset;
    }
    PointCloud out;
    out.points.resize(e.count);
    for (std::size_t i = 0; i < e.count; ++i)
        out.points[i] = Eigen::Vector3f(float(q[3 * i]), float(q[3 * i + 1]), float(q[3 * i + 2])) * e.scale;
    return out;
}

std::size_t CloudArchive::memoryBytes() const {
    return entries_.capacity() * sizeof(Entry) + data_.capacity() * sizeof(std::int16_t);
}

}  // namespace ndtslam
