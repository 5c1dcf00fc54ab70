// What the tools read back from earlier outputs: an eval folder's summary.json (eval
// --compare) and a run's run.json (calibrate); the first byte picks the reader.
#include <string>

#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/eval/metrics.hpp"
#include "ndtslam/uncertainty/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    try {
        if (data[0] % 2 == 0) {
            ndtslam::eval::compareTable({{"eval", text}});
        } else {
            ndtslam::uncertainty::CalibrationRun run;
            ndtslam::uncertainty::applyRunSettings(text, "run.json", run);
            if (!(run.run_scale >= 0.0)) __builtin_trap();
        }
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
