#include "ndtslam/io/files.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

void writeFilesAtomically(const std::string& dir,
                          const std::vector<std::pair<std::string, std::string>>& files) {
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

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) out.push_back(field);
    return out;
}

}  // namespace ndtslam::io
