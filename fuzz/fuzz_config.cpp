// The YAML run configuration (what --config reads), then the range checks.
#include "../src/app/run_config.hpp"
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = ndtslam::fuzz::inputFile(data, size, ".yaml");
    try {
        ndtslam::graph::SlamConfig c;
        ndtslam::app::applyYamlConfig(path, c);
        ndtslam::app::validateConfig(c, path);
        ndtslam::app::configToYaml(c);
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
