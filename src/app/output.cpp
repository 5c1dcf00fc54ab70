#include "output.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/sim/simulate.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;

std::unique_ptr<io::ScanSequence> openScans(const std::string& input, const std::string& topic) {
    std::error_code ec;
    const std::string ext = fs::path(input).extension().string();
    if (io::looksLikeBag(input) || (ext == ".bag" && !fs::is_directory(input, ec))) {
        io::BagScanOptions b;
        b.topic = topic;
        return io::openBagSequence(input, b);
    }
    if (!topic.empty()) throw Error("--topic", "applies to ROS bags only; " + input + " is not one");
    if (sim::isReplayFolder(input)) return sim::openReplay(input);
    return io::openSequence(input);
}

void writeAll(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw Error(dir, "cannot create output folder");
    std::vector<std::string> tmps;
    auto cleanup = [&] {
        for (const auto& t : tmps) fs::remove(t, ec);
    };
    for (const auto& [name, content] : files) {
        const std::string tmp = dir + "/." + name + ".tmp";
        std::ofstream f(tmp, std::ios::binary);
        if (!f) {
            cleanup();
            throw Error(dir, "output folder is not writable");
        }
        tmps.push_back(tmp);
        f << content;
        f.close();
        if (!f) {
            cleanup();
            throw Error(dir + "/" + name, "write failed");
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        fs::rename(tmps[i], dir + "/" + files[i].first, ec);
        if (ec) {
            cleanup();
            throw Error(dir + "/" + files[i].first, "cannot move into place: " + ec.message());
        }
    }
}

std::vector<std::string> splitFields(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) out.push_back(field);
    return out;
}

}  // namespace ndtslam::app
