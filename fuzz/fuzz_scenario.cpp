// A simulation folder's scenario.json (what run and demo read to replay or describe a drive).
#include <filesystem>
#include <fstream>

#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/sim/simulate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace fs = std::filesystem;
    const fs::path dir = ndtslam::fuzz::scratchPath(".sim");
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "scenario.json", std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
    try {
        const ndtslam::sim::ScenarioConfig c = ndtslam::sim::readScenarioConfig(dir.string());
        if (!(c.duration > 0.0 && c.duration <= 4000.0)) __builtin_trap();  // a drive that can be cast
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
