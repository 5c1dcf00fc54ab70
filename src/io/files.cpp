#include "ndtslam/io/files.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"

namespace ndtslam::io {

namespace fs = std::filesystem;

void writeFilesAtomically(const std::string& dir,
                          const std::vector<std::pair<std::string, std::string>>& files) {
    std::error_code ec;
    const bool created = !fs::exists(dir, ec);
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw Error(dir, "cannot create output folder" + (ec ? ": " + ec.message() : ""));
    std::vector<std::string> tmps;
    auto cleanup = [&] {
        for (const auto& t : tmps) fs::remove(t, ec);
        if (created) fs::remove_all(dir, ec);  // a folder of ours: nothing half-written stays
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
            const std::string why = std::strerror(errno);  // EFBIG, ENOSPC, EDQUOT: what the OS said
            cleanup();
            throw Error(dir + "/" + name, "write failed: " + why);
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

void writeFileAtomically(const std::string& path, const std::string& content) {
    const fs::path p(path);
    if (p.filename().empty()) throw Error(path, "names a folder, not a file");
    writeFilesAtomically(p.has_parent_path() ? p.parent_path().string() : ".", {{p.filename().string(), content}});
}

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) out.push_back(field);
    return out;
}

namespace {

// The column positions of `names` (all needed) and of those `optional` ones the header has.
std::vector<std::pair<std::string, std::size_t>> csvColumns(const std::string& path,
                                                            const std::vector<std::string>& header,
                                                            const std::vector<std::string>& names,
                                                            const std::vector<std::string>& optional) {
    std::vector<std::pair<std::string, std::size_t>> cols;
    for (const auto& n : names) {
        const auto it = std::find(header.begin(), header.end(), n);
        if (it == header.end()) throw Error(path, "has no column '" + n + "'");
        cols.emplace_back(n, std::size_t(it - header.begin()));
    }
    for (const auto& n : optional) {
        const auto it = std::find(header.begin(), header.end(), n);
        if (it != header.end()) cols.emplace_back(n, std::size_t(it - header.begin()));
    }
    return cols;
}

}  // namespace

std::map<std::string, std::vector<double>> readCsvColumns(const std::string& path,
                                                          const std::vector<std::string>& names,
                                                          const std::vector<std::string>& optional) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open");
    std::string line;
    if (!std::getline(f, line)) throw Error(path, "is empty");
    const auto cols = csvColumns(path, splitCsvLine(line), names, optional);
    std::map<std::string, std::vector<double>> out;
    for (const auto& [name, at] : cols) out[name];  // a file of a header alone: empty columns
    for (std::size_t row = 2; std::getline(f, line); ++row) {
        if (line.empty() || line == "\r") continue;
        const std::vector<std::string> v = splitCsvLine(line);
        const std::string where = "line " + std::to_string(row);
        for (const auto& [name, at] : cols) {
            if (at >= v.size()) throw Error(path, where + " is short");
            const char* text = v[at].c_str();
            char* end = nullptr;
            const double x = std::strtod(text, &end);
            while (end && (*end == ' ' || *end == '\r')) ++end;
            if (end == text || *end != '\0' || !std::isfinite(x))
                throw Error(path, where + ", column " + name + ": not a finite number ('" + v[at] + "')");
            out[name].push_back(x);
        }
    }
    return out;
}

}  // namespace ndtslam::io
