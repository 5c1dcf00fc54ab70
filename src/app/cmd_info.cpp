// `ndtslam info INPUT`: what a sequence folder (or one scan file) holds.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "output.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/sequence.hpp"

namespace ndtslam::app {

namespace {

// A bag: every topic with its type, message count and time range, then the scans of the
// PointCloud2 topic (`topic`, or the only one) as for a folder.
int runInfo(const std::string& input, bool all_points, const std::string& topic) {
    std::error_code ec;
    std::unique_ptr<io::ScanSequence> seq;
    if (io::looksLikeBag(input)) {
        // Every topic with its type, message count and time range, then the scans of the
        // PointCloud2 topic (`topic`, or the only one) as for a folder. Opened before anything
        // is printed, so that a wrong --topic prints nothing but the error.
        const auto topics = io::bagTopics(input);
        const auto clouds = std::count_if(topics.begin(), topics.end(),
                                          [](const io::BagTopic& t) { return t.type == "sensor_msgs/PointCloud2"; });
        if (!topic.empty() || clouds == 1) seq = openScans(input, topic);
        std::cout << input << ": ROS1 bag, " << topics.size() << " topics\n";
        for (const auto& t : topics)
            std::cout << "  " << t.name << "  " << t.type << "  " << t.messages << " messages  t "
                      << std::fixed << std::setprecision(3) << t.t0 << " .. " << t.t1 << "\n";
        if (!seq) return 0;  // no PointCloud2 topic, or several to choose from
    } else if (std::filesystem::is_regular_file(input, ec)) {
        if (!topic.empty()) throw Error("--topic", "applies to ROS bags only; " + input + " is not one");
        io::ReadInfo info;
        const PointCloud c = io::readPointCloud(input, {}, &info);
        std::cout << input << ": " << info.format << ", " << info.points_in_file << " points ("
                  << info.dropped_nonfinite << " non-finite dropped)"
                  << (info.kitti_stride ? ", " + std::to_string(info.kitti_stride) + "-byte records" : "")
                  << (c.hasIntensity() ? ", with intensity" : "")
                  << (info.time_field.empty() ? "" : ", per-point time '" + info.time_field + "'")
                  << (info.ring_field.empty() ? "" : ", ring '" + info.ring_field + "'") << "\n";
        if (!info.time_note.empty()) std::cerr << "ndtslam: warning: " << input << ": " << info.time_note << "\n";
        return 0;
    } else {
        seq = openScans(input, topic);
    }
    for (const auto& w : seq->warnings) std::cerr << "ndtslam: warning: " << w << "\n";
    const std::size_t n = seq->size();
    std::cout << input << ": " << n << " scans, t " << std::fixed << std::setprecision(3) << seq->time(0)
              << " .. " << seq->time(n - 1) << " s (" << (seq->time(n - 1) - seq->time(0)) << " s";
    if (n > 1) std::cout << ", " << std::setprecision(2) << double(n - 1) / (seq->time(n - 1) - seq->time(0)) << " Hz";
    std::cout << ")\n";
    // Point counts of the first, middle and last scans (all of them with --all).
    std::vector<std::size_t> which;
    if (all_points) {
        for (std::size_t i = 0; i < n; ++i) which.push_back(i);
    } else {
        which = {0, n / 2, n - 1};
        which.erase(std::unique(which.begin(), which.end()), which.end());
    }
    for (std::size_t i : which) {
        const PointCloud c = seq->load(i);
        std::cout << "  " << std::filesystem::path(seq->name(i)).filename().string() << "  t " << std::setprecision(3)
                  << seq->time(i) << "  " << c.size() << " points" << (c.hasIntensity() ? ", intensity" : "")
                  << (c.hasTime() ? ", per-point time" : "")
                  << (c.hasRing() ? ", ring" : "") << "\n";
    }
    return 0;
}

}  // namespace

Action addInfoCommand(CLI::App& app) {
    auto input = std::make_shared<std::string>();
    auto topic = std::make_shared<std::string>();
    auto all = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand("info", "What a sequence folder, a ROS1 bag or a scan file holds");
    sub->add_option("INPUT", *input, "folder (KITTI layout or scans), ROS1 bag or one .pcd/.ply/.bin")->required();
    sub->add_option("--topic", *topic, "bag: the PointCloud2 topic whose scans to describe");
    sub->add_flag("--all", *all, "point counts of every scan");
    return [input, all, topic] { return runInfo(*input, *all, *topic); };
}

}  // namespace ndtslam::app
