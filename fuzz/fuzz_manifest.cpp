// The batch manifest (ndtslam batch MANIFEST): the YAML list of drives, each entry checked.
#include "../src/app/batch.hpp"
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        ndtslam::app::readManifest(ndtslam::fuzz::inputFile(data, size, ".yaml"));
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
