#include "ndtslam/io/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/rosbag_io.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

namespace {

class FolderSequence : public ScanSequence {
public:
    std::vector<std::string> files;
    std::vector<double> times;
    std::size_t size() const override { return files.size(); }
    double time(std::size_t i) const override { return times[i]; }
    std::string name(std::size_t i) const override { return files[i]; }
    PointCloud load(std::size_t i) const override {
        ReadOptions options;
        options.stamp = times[i];
        return readPointCloud(files[i], options);
    }
};

std::vector<double> readTimes(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open");
    std::vector<double> t;
    std::string line;
    for (int no = 1; std::getline(f, line); ++no) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        char* end = nullptr;
        const double v = std::strtod(line.c_str(), &end);
        if (end == line.c_str() || !std::isfinite(v))
            throw Error(path + ":" + std::to_string(no), "expected a time in seconds");
        if (!t.empty() && !(v > t.back()))
            throw Error(path + ":" + std::to_string(no), "times must increase strictly");
        t.push_back(v);
    }
    return t;
}

}  // namespace

bool looksLikeBag(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    std::ifstream f(path, std::ios::binary);
    char magic[9] = {};
    f.read(magic, 9);
    return f.gcount() == 9 && std::string(magic, 9) == "#ROSBAG V";
}

namespace {

std::unique_ptr<FolderSequence> listFolder(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path, "no such file or folder");
    if (!fs::is_directory(path, ec))
        throw Error(path, "expected a folder of scans (KITTI layout or *.pcd/*.ply/*.bin)");
    auto seq = std::make_unique<FolderSequence>();
    std::string dir = path;
    if (fs::is_directory(fs::path(path) / "velodyne", ec)) dir = (fs::path(path) / "velodyne").string();
    seq->kitti_layout = dir != path;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
        if (ext != ".pcd" && ext != ".ply" && ext != ".bin") continue;
        // A scan's name that leads nowhere (a symbolic link loop or a dangling link) is an
        // error, not a scan left out in silence.
        std::error_code status_ec;
        const bool regular = e.is_regular_file(status_ec);
        if (status_ec) throw Error(e.path().string(), "cannot be read: " + status_ec.message());
        if (regular) seq->files.push_back(e.path().string());
    }
    if (ec) throw Error(dir, "cannot list the folder: " + ec.message());
    std::sort(seq->files.begin(), seq->files.end());
    if (seq->files.empty()) throw Error(path, "contains no .pcd, .ply or .bin scans");
    // A simulated drive (`ndtslam simulate` writes scenario.json beside its scans) is in the
    // layout, but its sensor is the simulator's, not KITTI's recording with its own calibration.
    seq->kitti_layout = seq->kitti_layout && fs::path(seq->files.front()).extension() == ".bin" &&
                        !fs::exists(fs::path(path) / "scenario.json", ec);
    const fs::path times_file = fs::path(path) / "times.txt";
    if (fs::exists(times_file, ec)) {
        seq->times = readTimes(times_file.string());
        if (seq->times.size() < seq->files.size())
            throw Error(times_file.string(), "has " + std::to_string(seq->times.size()) +
                                                 " times for " + std::to_string(seq->files.size()) + " scans");
        seq->times.resize(seq->files.size());
        return seq;
    }
    // Times in the file names?
    std::vector<double> stamps;
    for (const auto& f : seq->files) {
        const std::string stem = fs::path(f).stem().string();
        char* end = nullptr;
        const double v = std::strtod(stem.c_str(), &end);
        if (end == stem.c_str() || *end != '\0' || !std::isfinite(v)) break;
        stamps.push_back(v);
    }
    bool named = stamps.size() == seq->files.size() && stamps.size() > 1;
    if (named) {
        if (stamps.front() > 1e12)
            for (double& s : stamps) s *= 1e-9;  // nanoseconds (ROS-style names)
        // KITTI-style frame numbers (000000, 000001, ...) are indices, not times.
        const bool indices = stamps.front() == 0.0 && stamps.back() == double(stamps.size() - 1);
        for (std::size_t i = 1; i < stamps.size() && named; ++i) named = stamps[i] > stamps[i - 1];
        if (named && !indices) {
            seq->times = stamps;
            return seq;
        }
    }
    for (std::size_t i = 0; i < seq->files.size(); ++i) seq->times.push_back(0.1 * double(i));
    seq->warnings.push_back(path + ": no times.txt and no times in the file names; assuming 10 Hz");
    return seq;
}

}  // namespace

std::unique_ptr<ScanSequence> openSequence(const std::string& path) {
    std::unique_ptr<FolderSequence> seq = listFolder(path);
    // The first scan tells which per-point fields the folder carries; a time field that cannot
    // be used is said once here rather than per scan.
    ReadOptions options;
    options.stamp = seq->times.front();
    ReadInfo info;
    readPointCloud(seq->files.front(), options, &info);
    if (!info.time_note.empty())
        seq->warnings.push_back(seq->files.front() + ": " + info.time_note +
                                " (scans are deskewed as if they had no times)");
    seq->time_field = info.time_field;
    seq->ring_field = info.ring_field;
    return seq;
}

std::unique_ptr<ScanSequence> openScans(const std::string& input, const std::string& topic) {
    std::error_code ec;
    const std::string ext = std::filesystem::path(input).extension().string();
    if (looksLikeBag(input) || (ext == ".bag" && !std::filesystem::is_directory(input, ec))) {
        BagScanOptions b;
        b.topic = topic;
        return openBagSequence(input, b);
    }
    if (!topic.empty()) throw Error("--topic", "applies to ROS bags only; " + input + " is not one");
    return openSequence(input);
}

MemorySequence::MemorySequence(std::vector<PointCloud> scans, std::vector<double> times,
                               std::vector<std::string> names)
    : scans_(std::move(scans)), times_(std::move(times)), names_(std::move(names)) {
    if (times_.size() != scans_.size())
        throw Error("scans", std::to_string(scans_.size()) + " scans but " + std::to_string(times_.size()) + " times");
    if (!names_.empty() && names_.size() != scans_.size())
        throw Error("scans", std::to_string(scans_.size()) + " scans but " + std::to_string(names_.size()) + " names");
    for (std::size_t i = 1; i < times_.size(); ++i)
        if (!(times_[i] > times_[i - 1])) throw Error("scan " + std::to_string(i), "time does not increase");
    if (!scans_.empty()) {
        time_field = scans_.front().hasTime() ? "time" : "";
        ring_field = scans_.front().hasRing() ? "ring" : "";
    }
}

std::string MemorySequence::name(std::size_t i) const {
    return names_.empty() ? "scan " + std::to_string(i) : names_.at(i);
}

}  // namespace ndtslam::io
