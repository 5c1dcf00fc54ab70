#pragma once
// The library's front door: a configuration and a scan source in; the trajectory, its
// reliability, the loops, the map and the run's statistics out. `ndtslam run` is a thin layer
// over run() and writeOutputs().
#include <Eigen/Geometry>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ndtslam/graph/slam.hpp"
#include "ndtslam/io/gnss_io.hpp"
#include "ndtslam/io/reliability_csv.hpp"
#include "ndtslam/io/sequence.hpp"
#include "ndtslam/odometry/sensor.hpp"
#include "ndtslam/odometry/vertical.hpp"
#include "ndtslam/urban/traffic.hpp"

namespace ndtslam::pipeline {

// The frame the outputs are written in. FirstScan: the first scan's sensor frame (what evo and
// the KITTI tools expect). Level: that frame turned, without yaw, so that z is the first scan's
// road normal. With GNSS priors the outputs are in local ENU whatever is asked.
enum class WorldFrame { FirstScan, Level };
WorldFrame worldFrameFromString(const std::string& s);  // "first-scan" | "level"

// An absolute position (local ENU, m) with its covariance, e.g. a GNSS fix.
struct PositionPrior {
    double t = 0.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

struct Options {
    graph::SlamConfig slam = graph::SlamConfig::forMode(odometry::Mode::Default);
    // Sensor preset: a name of odometry::sensorNames(), "none", or "auto" (default mode
    // guesses it from the first scan; paper mode applies none unless one is named).
    std::string sensor = "auto";
    odometry::UserSet user;  // fields the user set, which a preset leaves alone
    WorldFrame world_frame = WorldFrame::FirstScan;
    std::vector<PositionPrior> priors;
    bool traffic = false;  // count vehicles around the ego per scan (Result::traffic)
    urban::TrafficConfig traffic_config;
    // Where old keyframe scans are archived (an anonymous file): "" for the temporary folder.
    std::string archive_folder;
    // Scans [first, last) of the source.
    std::size_t first = 0, last = std::numeric_limits<std::size_t>::max();
};

// GNSS fixes as position priors in local ENU about `origin` (default: the first fix), each with
// its own standard deviations or else the configuration's; `used` gets the origin taken.
std::vector<PositionPrior> priorsFromFixes(const std::vector<io::GnssFix>& fixes, const graph::GnssConfig& config,
                                           const std::optional<io::Geodetic>& origin = std::nullopt,
                                           io::Geodetic* used = nullptr);

// Front-end callbacks; the library itself never prints.
struct Hooks {
    std::function<void(const std::string&)> warning;                    // one line each
    std::function<void(std::size_t done, std::size_t total)> progress;  // after every scan
};

struct SensorChoice {
    std::string preset = "none";  // the preset applied, or "none"
    std::string evidence;         // why: named by the user, or what the guess saw
    std::string warning;          // non-empty when nothing could be told
};

// The preset of `name` (see Options::sensor) applied to `config`, from the first scan.
SensorChoice chooseSensor(const std::string& name, const PointCloud& first_scan, bool kitti_layout,
                          const odometry::UserSet& user, odometry::OdometryConfig& config);

struct TrafficRow {
    double t = 0.0;
    int vehicles = 0, moving = 0;
    std::string traffic_class;
};

struct Stats {
    std::size_t scans = 0, keyframes = 0, degenerate_scans = 0, skipped_scans = 0;
    std::size_t unreliable_matches = 0, loops_accepted = 0, ground_scans = 0;
    double moving_points_removed = 0.0;  // summed over the scans
    double vehicles = 0.0;               // with traffic: summed over the scans
    double load_ms = 0.0, preprocess_ms = 0.0, register_ms = 0.0, map_ms = 0.0;  // summed
    double graph_ms = 0.0, loops_ms = 0.0;
    double loop_s = 0.0;  // the scans alone: reading, matching, local map
};

struct Result {
    Options options;  // as used: the sensor preset applied to options.slam
    SensorChoice sensor;
    std::string world_frame;                                  // "first scan", "level" or "enu"
    Eigen::Isometry3d world = Eigen::Isometry3d::Identity();  // output world <- SLAM world
    std::vector<odometry::OdometryStep> steps;                // per scan (Hessians cleared)
    std::vector<Eigen::Isometry3d> odometry;            // per scan, chained odometry, output world
    std::vector<Eigen::Isometry3d> optimized;           // per scan, after the graph, output world
    std::vector<std::optional<Eigen::Vector3d>> roads;  // each scan's road normal (sensor)
    std::vector<io::ReliabilityRow> reliability;        // per scan
    std::vector<graph::LoopRecord> loops;
    std::vector<double> loop_from_t, loop_to_t;  // per loop: the keyframes' times
    std::vector<TrafficRow> traffic;             // per scan with Options::traffic
    odometry::VerticalConsistency vertical;
    // The lasers' common elevation error left after the applied vertical correction, from the
    // road seen from successive keyframes (odometry::elevationErrorFromPair). Evidence, not a
    // correction: a scatter of the single lasers' elevations reads as a common error too.
    odometry::ElevationError elevation_error;
    std::size_t priors_used = 0;
    std::string prior_note;
    Stats stats;
    std::shared_ptr<const graph::Slam> slam;  // keyframe clouds and the graph, for the map
};

// What add() computes from a scan alone, before it needs the pipeline's state; made ahead,
// e.g. on another thread while the previous scan is matched.
struct PreparedScan {
    odometry::PreparedScan scan;
    std::optional<Eigen::Vector3d> road;  // the scan's road normal (sensor frame)
};

// Live use, one scan at a time (a vehicle, a ROS node): add() matches each scan as it comes
// and returns its step (pose, verdict, uncertainty); finish() optimises the graph once more
// and returns the whole result. The first scan chooses the sensor preset (Options::sensor).
class Pipeline {
  public:
    explicit Pipeline(Options options, Hooks hooks = {});
    ~Pipeline();
    Pipeline(const Pipeline&) = delete;
    Pipeline& operator=(const Pipeline&) = delete;
    // Scans in time order. `kitti_layout`: the scans are KITTI's (for the sensor guess).
    // Throws Error for a scan that cannot be matched (the first with too few points).
    const odometry::OdometryStep& add(double t, const PointCloud& scan,
                                      const PreparedScan* prepared = nullptr,
                                      bool kitti_layout = false);
    bool started() const;  // the first scan is in: prepare() may be called
    // A prior for the final solve (finish()), e.g. a GNSS fix that arrived live; the outputs are
    // then in local ENU, as with Options::priors.
    void addPositionPrior(const PositionPrior& prior);
    // The odometry's local map now (odometry::Odometry::localMap); empty before the first scan.
    PointCloud localMap() const;
    PreparedScan prepare(const PointCloud& scan) const;  // thread-safe
    Result finish();                                     // once, after the last scan

    // Live views between add() calls, in the first scan's frame (what a ROS node publishes):
    struct TimedPose {
        double t = 0.0;
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    };
    std::vector<TimedPose> keyframes() const;  // the graph's, at their poses after the last solve
    std::size_t loopsVerified() const;        // loop edges added to the graph so far
    Eigen::Isometry3d mapFromOdometry() const;  // graph::Slam::liveCorrection()
    double radius95() const;                    // graph::Slam::liveRadius95()
    // Every scan's time and pose at the keyframes' poses now (graph::Slam::livePoses()).
    std::vector<TimedPose> trajectory() const;
    // The keyframe scans at those poses as voxel centroids (map.pcd's points so far).
    PointCloud map(double voxel) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The whole source through a Pipeline, reading and preparing the next scan on a second thread
// when the configuration has more than one (the same result as in order). Throws Error naming
// the scan.
Result run(const Options& options, const io::ScanSequence& scans, const Hooks& hooks = {});

struct MapStats {
    std::size_t points = 0;
    unsigned parts = 1;  // passes over the keyframes
};

// The keyframe scans at their optimised poses as voxel centroids, written as PCD. At most
// max_voxels voxels are held at once: a larger map is built in several passes, each a disjoint
// share of the voxels, with the same result whatever the number of passes.
MapStats writeMap(const std::string& path, const Result& result, double voxel = 0.2,
                  std::size_t max_voxels = 4000000);

// The same points in memory, in one pass: map.pcd's points (at the same voxel) in the same order.
PointCloud mapCloud(const Result& result, double voxel = 0.2);

struct OutputOptions {
    double map_voxel = 0.2;
    std::size_t map_max_voxels = 4000000;
    // JSON members (text of an object, "{...}") that run.json starts with: input, meta, config.
    std::string run_json_head = "{}";
    // With position priors: JSON members (an object's text) run.json's "gnss" starts with.
    std::string gnss_json;
    double time_s = 0.0;  // the whole run's time, for run.json (0: the scans' loop time)
};

// odometry.tum, trajectory.tum/.kitti, reliability.csv, loops.csv, run.json, map.pcd and
// with traffic traffic.csv into `dir`: all of them or none.
MapStats writeOutputs(const std::string& dir, const Result& result,
                      const OutputOptions& options = {});

}  // namespace ndtslam::pipeline
