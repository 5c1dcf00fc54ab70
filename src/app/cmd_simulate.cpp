// `ndtslam simulate`: one of the paper's six scenarios as a sequence folder with ground truth.
#include <cmath>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/simulate.hpp"
#include "progress.hpp"

namespace ndtslam::app {

namespace {

struct SimulateOptions {
    std::string scenario, out, bag, lidar;  // lidar: empty for the scenario's sensor
    std::uint64_t seed = 1;
    double duration = NAN;  // NAN: the preset's
    bool no_distortion = false, no_scans = false, quiet = false, list = false;
    double mount_pitch = 0.0, elevation_bias = 0.0;
    double camber_percent = 100.0 * sim::ScenarioConfig{}.camber;
    double laser_offsets = sim::LidarConfig{}.laser_offset_sd_deg;
    double ride = sim::RideConfig{}.scale;
};

// The drive as a ROS1 bag, as a recorder on the car would write it: /velodyne_points
// (PointCloud2 with a per-point `time` field, seconds from the stamp = sweep middle),
// /gnss/fix (NavSatFix from gt_llh.csv, 1 Hz) and /ground_truth/odometry (nav_msgs/Odometry,
// the exact LiDAR pose in ENU at each scan).
void writeSimulationBag(const sim::Scenario& sc, const std::string& folder, const std::string& path,
                        Progress& progress) {
    auto fixes = io::readGnssLog(folder + "/gt_llh.csv", io::parseGnssColumns("time=0,lat=1,lon=2,h=3"));
    for (auto& f : fixes) {  // the simulated receiver's own standard deviations
        f.sd_e = f.sd_n = sc.config.gnss_sd_horizontal;
        f.sd_u = sc.config.gnss_sd_vertical;
    }
    const sim::LidarSimulator lidar(sc);
    io::BagWriter bag(path);
    std::size_t next_fix = 0;
    for (int k = 0; k < sc.scans(); ++k) {
        const double t = sc.scanTime(k);
        for (; next_fix < fixes.size() && fixes[next_fix].t <= t; ++next_fix) bag.writeFix("/gnss/fix", fixes[next_fix]);
        const PointCloud scan = lidar.timedScan(k);
        bag.writeOdometry("/ground_truth/odometry", t, sc.lidarPose(t));
        bag.writeCloud("/velodyne_points", t, scan);
        progress.update(std::size_t(k + 1));
    }
    for (; next_fix < fixes.size(); ++next_fix) bag.writeFix("/gnss/fix", fixes[next_fix]);
    bag.close();
}

int runSimulate(const SimulateOptions& o) {
    if (o.list) {
        for (const auto& n : sim::presetNames()) {
            const sim::ScenarioConfig c = sim::scenarioPreset(n);
            std::cout << n << "  " << c.duration << " s\n";
        }
        std::cout << sim::kRealismScenario << "  " << sim::scenarioPreset(sim::kRealismScenario).duration
                  << " s (realism check against KITTI)\n";
        return 0;
    }
    if (o.scenario.empty()) throw Error("--scenario", "is required (see --list)");
    if (o.out.empty()) throw Error("--out", "is required");
    if (!o.bag.empty() && !io::rosbagSupported())
        throw Error(o.bag, "this ndtslam was built without ROS bag support");
    sim::ScenarioConfig c = sim::scenarioPreset(o.scenario);
    c.seed = o.seed;
    if (!std::isnan(o.duration)) sim::setDuration(c, o.duration, "--duration");
    if (!o.lidar.empty()) c.lidar = sim::lidarPreset(o.lidar);
    c.lidar.distortion = !o.no_distortion;
    if (!(std::abs(o.mount_pitch) <= 10.0)) throw Error("--mount-pitch", "must be within +-10 deg");
    c.lidar.mount_pitch_deg = o.mount_pitch;
    if (!(std::abs(o.elevation_bias) <= 2.0)) throw Error("--elevation-bias", "must be within +-2 deg");
    c.lidar.elevation_bias_deg = o.elevation_bias;
    if (!(o.laser_offsets >= 0.0 && o.laser_offsets <= 1.0))
        throw Error("--laser-offsets", "must be within 0-1 deg");
    c.lidar.laser_offset_sd_deg = o.laser_offsets;
    c.camber = o.camber_percent / 100.0;  // makeScenario checks its range
    c.ride.scale = o.ride;                 // and Ride this one's
    const sim::Scenario sc = sim::makeScenario(c);
    Progress progress(std::size_t(sc.scans()), o.quiet);
    sim::writeSimulation(sc, o.out, !o.no_scans, [&](int done, int) { progress.update(std::size_t(done)); });
    progress.finish();
    if (!o.bag.empty()) {
        Progress bag_progress(std::size_t(sc.scans()), o.quiet);
        writeSimulationBag(sc, o.out, o.bag, bag_progress);
        bag_progress.finish();
    }
    if (!o.quiet)
        std::cerr << "ndtslam simulate: " << o.scenario << ", " << sc.scans() << " scans, "
                  << sc.city.buildings.size() << " buildings, " << sc.actors.size()
                  << " other vehicles -> " << o.out << "\n";
    return 0;
}

}  // namespace

Action addSimulateCommand(CLI::App& app) {
    auto o = std::make_shared<SimulateOptions>();
    CLI::App* sub =
        app.add_subcommand("simulate", "Synthetic LiDAR drive (the paper's HDL-32E by default) of one of its six scenarios");
    sub->add_option("--scenario", o->scenario, "exp1-sparse-normal ... exp6-suburban-dense (--list)");
    sub->add_option("--out", o->out, "output sequence folder");
    sub->add_option("--seed", o->seed, "random seed (default 1): same seed, same files");
    sub->add_option("--duration", o->duration, "seconds (default: the paper's duration)");
    sub->add_flag("--no-distortion", o->no_distortion, "every firing at the sweep's mid time");
    sub->add_option("--lidar", o->lidar,
                    "hdl32e | hdl64e | vlp16 | os1-64: the sensor and its mount (default: the "
                    "scenario's, hdl32e but for kitti-residential's hdl64e)");
    sub->add_option("--mount-pitch", o->mount_pitch,
                    "deg: the sensor tilted about the vehicle's lateral axis (+ up towards the front; default 0)");
    sub->add_option("--elevation-bias", o->elevation_bias,
                    "deg: added to every laser's reported elevation (a calibration error; default 0)");
    sub->add_option("--laser-offsets", o->laser_offsets,
                    "deg (1 sigma): each laser's calibration residual in elevation and azimuth")
        ->capture_default_str();
    sub->add_option("--camber", o->camber_percent,
                    "percent: the carriageway's crossfall from the crown to the kerbs, the vehicles "
                    "rolling with it (road design: 2.5; 0: a flat carriageway)")
        ->capture_default_str();
    sub->add_option("--ride", o->ride,
                    "the ego body's roll and pitch on its suspension, as a share of the ride "
                    "measured in KITTI 00 (0: a rigid body on the road)")
        ->capture_default_str();
    sub->add_flag("--no-scans", o->no_scans,
                  "leave out velodyne/ (~1 MB a scan): `ndtslam run` ray casts the scans again");
    sub->add_option("--bag", o->bag,
                    "also write the drive as a ROS1 bag: /velodyne_points (with per-point time), "
                    "/gnss/fix, /ground_truth/odometry");
    sub->add_flag("--list", o->list, "list the scenarios");
    sub->add_flag("--quiet", o->quiet, "no progress line");
    return [o] { return runSimulate(*o); };
}

}  // namespace ndtslam::app
