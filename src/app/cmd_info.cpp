// `ndtslam info INPUT`: what a sequence folder (or one scan file) holds.
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/point_cloud_io.hpp"
#include "ndtslam/io/sequence.hpp"

namespace ndtslam::app {

namespace {

int runInfo(const std::string& input, bool all_points) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(input, ec)) {
        io::ReadInfo info;
        const PointCloud c = io::readPointCloud(input, {}, &info);
        std::cout << input << ": " << info.format << ", " << info.points_in_file << " points ("
                  << info.dropped_nonfinite << " non-finite dropped)"
                  << (info.kitti_stride ? ", " + std::to_string(info.kitti_stride) + "-byte records" : "")
                  << (c.hasIntensity() ? ", with intensity" : "") << "\n";
        return 0;
    }
    auto seq = (sim::isReplayFolder(input) ? sim::openReplay(input) : io::openSequence(input));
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
    for (std::size_t i : which)
        std::cout << "  " << std::filesystem::path(seq->name(i)).filename().string() << "  t " << std::setprecision(3)
                  << seq->time(i) << "  " << seq->load(i).size() << " points\n";
    return 0;
}

}  // namespace

Action addInfoCommand(CLI::App& app) {
    auto input = std::make_shared<std::string>();
    auto all = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand("info", "What a sequence folder or a scan file holds");
    sub->add_option("INPUT", *input, "folder (KITTI layout or scans) or one .pcd/.ply/.bin")->required();
    sub->add_flag("--all", *all, "point counts of every scan");
    return [input, all] { return runInfo(*input, *all); };
}

}  // namespace ndtslam::app
