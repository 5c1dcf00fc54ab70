// The CSV tables the tools read back: reliability.csv (eval --reliability, calibrate) and
// eval's errors.csv by named columns (calibrate); the first byte picks the reader.
#include <cmath>

#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/io/reliability_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::string path = ndtslam::fuzz::inputFile(data + 1, size - 1, ".csv");
    try {
        if (data[0] % 2 == 0) {
            const auto rows = ndtslam::io::readReliabilityCsv(path);
            for (std::size_t i = 0; i < rows.size(); ++i)
                if (!std::isfinite(rows[i].t) || (i > 0 && !(rows[i].t > rows[i - 1].t))) __builtin_trap();
        } else {
            for (const auto& [name, values] : ndtslam::io::readCsvColumns(path, {"t", "error_3d_m"}, {"rpe_rot_deg"}))
                for (double v : values)
                    if (!std::isfinite(v)) __builtin_trap();
        }
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
