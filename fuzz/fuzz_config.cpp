// The YAML run configuration (what --config reads), then the range checks.
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = ndtslam::fuzz::inputFile(data, size, ".yaml");
    try {
        const auto loaded = ndtslam::pipeline::loadConfigFile(path);
        ndtslam::pipeline::validateConfig(loaded.config, path);
        ndtslam::pipeline::configToYaml(loaded.config);
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
