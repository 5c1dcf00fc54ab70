#pragma once
// Shared by the libFuzzer targets: the readers take paths, so each input is written to one
// file per process (in /tmp, with the extension the reader dispatches on).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace ndtslam::fuzz {

// Inputs the reader took without an error: the replay checks that every seed is one.
inline int& acceptedInputs() {
    static int n = 0;
    return n;
}
inline void accepted() { ++acceptedInputs(); }

// This process's scratch path with the extension (a file or a folder the target makes).
inline std::string scratchPath(const std::string& ext) {
    return "/tmp/ndtslam-fuzz-" + std::to_string(getpid()) + ext;
}

inline std::string inputFile(const std::uint8_t* data, std::size_t size, const std::string& ext) {
    const std::string path = scratchPath(ext);
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return path;
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path;
}

}  // namespace ndtslam::fuzz
