#pragma once
#include <functional>
#include <string>

#include "ndtslam/io/sequence.hpp"
#include "ndtslam/sim/scenario.hpp"

namespace ndtslam::sim {

// Writes one simulated drive as a folder `ndtslam run` reads (KITTI layout):
//   velodyne/NNNNNN.bin  x,y,z,intensity float32 per point, sensor frame at firing time
//   times.txt            scan time stamps (s), the middle of each sweep
//   gt.tum               exact LiDAR pose in the local ENU frame at each scan time (10 Hz)
//   gt_llh.csv           1 Hz "RTK/INS": time,lat,lon,h,roll,pitch,heading of the LiDAR
//                        position with the vehicle's attitude, with Gauss-Markov noise
//   buildings.geojson    footprints (lon/lat) with `height` above `ground` (ellipsoidal m)
//   scenario.json        parameters, seed, true vehicle counts per scan
// The folder is built beside `out` and renamed into place; an existing simulation folder at
// `out` is replaced, any other existing folder is an error.
// Without `with_scans` the velodyne/ folder is left out (a scan is ~1 MB): `ndtslam run` then
// ray casts each scan again from scenario.json, bit for bit the same as the files.
void writeSimulation(const Scenario& scenario, const std::string& out, bool with_scans = true,
                     const std::function<void(int done, int total)>& progress = {});

// The scenario of a simulation folder: its preset, seed, duration and distortion switch from
// scenario.json. Throws Error naming the file when it is missing or not a simulation.
ScenarioConfig readScenarioConfig(const std::string& dir);

// True for a simulation folder without scans on disk.
bool isReplayFolder(const std::string& dir);
// Its scans, ray cast on demand (thread-safe loads).
std::unique_ptr<io::ScanSequence> openReplay(const std::string& dir);

}  // namespace ndtslam::sim
