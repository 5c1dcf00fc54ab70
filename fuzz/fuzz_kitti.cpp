// A KITTI odometry folder: poses.txt, calib.txt and times.txt, the input split into the three
// at its first two NUL bytes. The poses go through readKittiPoses with both, and the folder
// (with one fixed scan) through openSequence, which reads times.txt for the scans.
#include <filesystem>
#include <fstream>

#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/io/trajectory_io.hpp"

namespace {

std::string part(const std::uint8_t* data, std::size_t size, int index) {
    std::size_t begin = 0;
    for (int k = 0; k < index; ++k) {
        while (begin < size && data[begin] != 0) ++begin;
        if (begin < size) ++begin;
    }
    std::size_t end = begin;
    while (end < size && data[end] != 0) ++end;
    return std::string(reinterpret_cast<const char*>(data) + begin, end - begin);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fs = std::filesystem;
    const fs::path dir = ndtslam::fuzz::scratchPath(".kitti");
    fs::remove_all(dir);
    fs::create_directories(dir / "velodyne");
    const char* names[] = {"poses.txt", "calib.txt", "times.txt"};
    for (int k = 0; k < 3; ++k) std::ofstream(dir / names[k], std::ios::binary) << part(data, size, k);
    const float point[4] = {5.0f, 1.0f, 0.5f, 0.2f};
    std::ofstream(dir / "velodyne" / "000000.bin", std::ios::binary).write(reinterpret_cast<const char*>(point), sizeof point);
    try {
        const ndtslam::io::Trajectory t = ndtslam::io::readKittiPoses((dir / names[0]).string(), (dir / names[1]).string(),
                                                                     (dir / names[2]).string());
        for (const auto& p : t)
            if (!p.T.matrix().allFinite() || !std::isfinite(p.t)) __builtin_trap();
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    try {
        const auto seq = ndtslam::io::openSequence(dir.string());
        for (std::size_t i = 0; i < seq->size(); ++i)
            if (!std::isfinite(seq->time(i)) || (i > 0 && !(seq->time(i) > seq->time(i - 1)))) __builtin_trap();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
