// TUM and KITTI trajectories and GNSS/INS text logs: the first byte picks the reader.
#include "fuzz_util.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::string path = ndtslam::fuzz::inputFile(data + 1, size - 1, ".txt");
    try {
        switch (data[0] % 4) {
            case 0: ndtslam::io::readTum(path); break;
            case 1: ndtslam::io::readKittiPoses(path); break;
            case 2: {
                const auto fixes = ndtslam::io::readGnssLog(path, ndtslam::io::parseGnssColumns("time=0,lat=1,lon=2,h=3,roll=4,pitch=5,heading=6"));
                ndtslam::io::gnssToEnu(fixes, std::nullopt);
                break;
            }
            default: {
                const auto fixes = ndtslam::io::readGnssLog(path, ndtslam::io::parseGnssColumns("time=0,lat=1-3,lon=4-6,h=7"));
                ndtslam::io::gnssToEnu(fixes, std::nullopt);
            }
        }
        ndtslam::fuzz::accepted();
    } catch (const ndtslam::Error&) {
    }
    return 0;
}
