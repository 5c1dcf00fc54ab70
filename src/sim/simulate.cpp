#include "ndtslam/sim/simulate.hpp"

#include <GeographicLib/LocalCartesian.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/sim/lidar.hpp"
#include "ndtslam/sim/sensor_model.hpp"

namespace ndtslam::sim {

namespace fs = std::filesystem;

namespace {

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream f(p, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw Error(p.string(), "write failed");
}

void writeBin(const fs::path& p, const PointCloud& c) {
    std::vector<float> buf;
    buf.reserve(c.size() * 4);
    for (std::size_t i = 0; i < c.size(); ++i) {
        buf.insert(buf.end(), {c.points[i].x(), c.points[i].y(), c.points[i].z(), c.intensity[i]});
    }
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size() * sizeof(float)));
    f.close();
    if (!f) throw Error(p.string(), "write failed");
}

nlohmann::ordered_json configJson(const Scenario& sc) {
    const ScenarioConfig& c = sc.config;
    const CityConfig& cc = sc.city.config;
    const LidarConfig& l = c.lidar;
    nlohmann::ordered_json j;
    j["name"] = c.name;
    j["seed"] = c.seed;
    j["urbanization"] = toString(c.urbanization);
    if (!c.street.empty()) j["street"] = c.street;
    j["traffic"] = c.dense_traffic ? "dense" : "normal";
    j["duration_s"] = c.duration;
    j["speed_max_mps"] = c.speed_max;
    j["count_radius_m"] = c.count_radius;
    j["vehicles_range"] = {c.vehicles_min, c.vehicles_max};
    j["bus_share"] = c.bus_share;
    j["origin"] = {c.origin_lat, c.origin_lon, c.origin_h};
    j["gnss_sd_m"] = {c.gnss_sd_horizontal, c.gnss_sd_vertical};
    j["city"] = {{"block_m", cc.block}, {"carriageway_m", cc.carriageway}, {"sidewalk_m", cc.sidewalk},
                 {"height_m", {cc.height_min, cc.height_max}}, {"setback_m", {cc.setback_min, cc.setback_max}},
                 {"empty_lot", cc.empty_lot}, {"tree_spacing_m", cc.tree_spacing},
                 {"hill_amplitude_m", cc.hill_amplitude}, {"hill_wavelength_m", cc.hill_wavelength},
                 {"ramp_height_m", cc.ramp_height}, {"ramp_length_m", cc.ramp_length}, {"ramp_east_m", sc.city.ramp_x},
                 {"camber", cc.camber}, {"potholes_per_km", cc.potholes_per_km},
                 {"manhole_spacing_m", cc.manhole_spacing}, {"garden_fences", cc.garden_fences},
                 {"bicycles_per_100m", cc.bicycles}};
    j["ride"] = {{"scale", c.ride.scale}, {"roll_rate_deg_s", c.ride.roll_rate_deg},
                 {"pitch_rate_deg_s", c.ride.pitch_rate_deg},
                 {"full_speed_m_s", c.ride.full_speed}, {"frequency_hz", c.ride.frequency_hz},
                 {"damping", c.ride.damping}};
    j["lidar"] = {{"preset", l.preset}, {"model", l.model}, {"lasers", l.lasers}, {"elevation_deg", {l.elevation_min_deg, l.elevation_max_deg}},
                  {"firings", l.firings}, {"rate_hz", l.rate_hz}, {"range_m", {l.min_range, l.max_range}},
                  {"elevations_deg", laserElevationsDeg(l)}, {"laser_offset_sd_deg", l.laser_offset_sd_deg},
                  {"range_noise_m", l.range_noise}, {"beam_divergence_rad", l.beam_divergence},
                  {"footprint_noise", l.footprint_noise}, {"reference_reflectivity", l.reference_reflectivity},
                  {"backscatter_exponent", l.backscatter_exponent}, {"mixed_pixels", l.mixed_pixels},
                  {"dropout", l.dropout}, {"mount_height_m", l.mount_height},
                  {"mount_yaw_deg", l.mount_yaw_deg}, {"mount_pitch_deg", l.mount_pitch_deg},
                  {"elevation_bias_deg", l.elevation_bias_deg},
                  {"distortion", l.distortion},
                  {"spin", "clockwise from -x; time stamp = middle of the sweep"}};
    return j;
}

}  // namespace

namespace {

// The scans (with_scans), times.txt and gt.tum of every scan, and the vehicles around each.
struct ScanFiles {
    std::size_t points = 0;
    double vehicle_sum = 0.0;
    nlohmann::ordered_json counts = nlohmann::ordered_json::array(), moving = nlohmann::ordered_json::array();
};
ScanFiles writeScans(const Scenario& sc, const fs::path& tmp, bool with_scans,
                     const std::function<void(int, int)>& progress) {
    const LidarSimulator lidar(sc);
    const int N = sc.scans();
    std::ostringstream times, gt;
    times << std::setprecision(12);
    ScanFiles f;
    for (int k = 0; k < N; ++k) {
        throwIfStopRequested();
        if (with_scans) {
            const PointCloud scan = lidar.scan(k);
            char name[32];
            std::snprintf(name, sizeof(name), "%06d.bin", k);
            writeBin(tmp / "velodyne" / name, scan);
            f.points += scan.size();
        }
        const double t = sc.scanTime(k);
        times << t << '\n';
        gt << io::tumLine(t, sc.lidarPose(t));
        int m = 0;
        const int n = sc.vehiclesAround(t, &m);
        f.counts.push_back(n);
        f.moving.push_back(m);
        f.vehicle_sum += n;
        if (progress) progress(k + 1, N);
    }
    writeText(tmp / "times.txt", times.str());
    writeText(tmp / "gt.tum", gt.str());
    return f;
}

// 1 Hz RTK/INS: LiDAR position (lever arm applied) with the vehicle's attitude and first-order
// Gauss-Markov errors (10 s correlation time), as gt_llh.csv.
std::string gnssLog(const Scenario& sc, const GeographicLib::LocalCartesian& enu) {
    const ScenarioConfig& c = sc.config;
    Rng rng(hash64(c.seed, 77, std::uint64_t(c.urbanization)));
    const double a = std::exp(-1.0 / 10.0), b = std::sqrt(1.0 - a * a);
    Eigen::Vector3d err(rng.normal(0, c.gnss_sd_horizontal), rng.normal(0, c.gnss_sd_horizontal),
                        rng.normal(0, c.gnss_sd_vertical));
    std::ostringstream llh;
    llh << "# time,lat,lon,h,roll,pitch,heading  (deg, ellipsoidal m; heading clockwise from north)\n"
        << std::setprecision(12);
    for (double t = sc.scanTime(0); t <= sc.scanTime(sc.scans() - 1) + 1e-9; t += 1.0) {
        const Eigen::Vector3d p = sc.lidarPose(t).translation() + err;
        const Eigen::Vector3d rpy = rpyFromRotation(sc.egoPose(t).linear());
        double lat = 0, lon = 0, h = 0;
        enu.Reverse(p.x(), p.y(), p.z(), lat, lon, h);
        const double heading = std::fmod(90.0 - rad2deg(rpy.z()) + 360.0, 360.0);
        llh << t << ',' << lat << ',' << lon << ',' << h << ',' << rad2deg(rpy.x()) << ',' << rad2deg(rpy.y()) << ','
            << heading << '\n';
        err = a * err + b * Eigen::Vector3d(rng.normal(0, c.gnss_sd_horizontal), rng.normal(0, c.gnss_sd_horizontal),
                                            rng.normal(0, c.gnss_sd_vertical));
    }
    return llh.str();
}

// Building footprints in lon/lat (GeoJSON is WGS84 by definition), with height and ground.
std::string buildingsGeoJson(const Scenario& sc, const GeographicLib::LocalCartesian& enu) {
    nlohmann::ordered_json features = nlohmann::ordered_json::array();
    for (const urban::Building& bd : sc.city.buildings) {
        nlohmann::ordered_json ring = nlohmann::ordered_json::array();
        Eigen::Vector2d centre = Eigen::Vector2d::Zero();
        for (const auto& p : bd.rings[0]) centre += p / double(bd.rings[0].size());
        for (std::size_t i = 0; i <= bd.rings[0].size(); ++i) {
            const auto& p = bd.rings[0][i % bd.rings[0].size()];
            double lat = 0, lon = 0, h = 0;
            enu.Reverse(p.x(), p.y(), 0.0, lat, lon, h);
            ring.push_back({lon, lat});
        }
        const double ground = sc.city.groundHeight(centre.x(), centre.y());
        features.push_back(
            {{"type", "Feature"},
             {"properties", {{"id", bd.id}, {"height", bd.top - ground}, {"ground", sc.config.origin_h + ground}}},
             {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
    }
    return nlohmann::ordered_json{{"type", "FeatureCollection"}, {"features", features}}.dump() + "\n";
}

std::string scenarioJson(const Scenario& sc, bool with_scans, const ScanFiles& f) {
    const int N = sc.scans();
    nlohmann::ordered_json j = configJson(sc);
    j["scans"] = N;
    j["scans_on_disk"] = with_scans;
    if (with_scans) j["points"] = f.points;
    const double s_end = sc.egoS(sc.scanTime(N - 1));
    j["route_length_m"] = s_end - sc.knot_s.front();
    j["stops"] = std::count_if(sc.city.stop_s.begin(), sc.city.stop_s.end(), [&](double s) { return s < s_end; });
    j["buildings"] = sc.city.buildings.size();
    j["actors"] = sc.actors.size();
    j["mean_vehicles"] = N > 0 ? f.vehicle_sum / N : 0.0;
    j["vehicles_per_scan"] = f.counts;
    j["moving_per_scan"] = f.moving;
    return j.dump(1) + "\n";
}

}  // namespace

void writeSimulation(const Scenario& sc, const std::string& out, bool with_scans,
                     const std::function<void(int, int)>& progress) {
    std::error_code ec;
    const fs::path dst(out);
    if (fs::exists(dst, ec) && !fs::is_empty(dst, ec) && !fs::exists(dst / "scenario.json", ec))
        throw Error(out, "exists and is not a simulation folder (no scenario.json); not replacing it");
    const fs::path tmp = dst.parent_path() / (dst.filename().string() + ".partial");
    fs::remove_all(tmp, ec);
    fs::create_directories(with_scans ? tmp / "velodyne" : tmp, ec);
    if (ec) throw Error(tmp.string(), "cannot create folder: " + ec.message());
    try {
        const ScanFiles f = writeScans(sc, tmp, with_scans, progress);
        const GeographicLib::LocalCartesian enu(sc.config.origin_lat, sc.config.origin_lon, sc.config.origin_h);
        writeText(tmp / "gt_llh.csv", gnssLog(sc, enu));
        writeText(tmp / "buildings.geojson", buildingsGeoJson(sc, enu));
        writeText(tmp / "scenario.json", scenarioJson(sc, with_scans, f));
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
    fs::remove_all(dst, ec);
    fs::rename(tmp, dst, ec);
    if (ec) {
        fs::remove_all(tmp, ec);
        throw Error(out, "cannot move the simulation into place");
    }
}

ScenarioConfig readScenarioConfig(const std::string& dir) {
    const std::string path = dir + "/scenario.json";
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open (not a simulation folder?)");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(f);
        ScenarioConfig c = scenarioPreset(j.at("name").get<std::string>());
        c.seed = j.at("seed").get<std::uint64_t>();
        setDuration(c, j.at("duration_s").get<double>(), path + ": duration_s");
        c.lidar = lidarPreset(j.at("lidar").value("preset", std::string("hdl32e")), path + ": lidar.preset");
        c.lidar.distortion = j.at("lidar").at("distortion").get<bool>();
        c.lidar.mount_pitch_deg = j.at("lidar").value("mount_pitch_deg", 0.0);
        c.lidar.elevation_bias_deg = j.at("lidar").value("elevation_bias_deg", 0.0);
        c.lidar.laser_offset_sd_deg =
            j.at("lidar").value("laser_offset_sd_deg", c.lidar.laser_offset_sd_deg);
        c.camber = j.at("city").value("camber", 0.0);
        c.ride.scale = j.contains("ride") ? j.at("ride").at("scale").get<double>() : 0.0;
        return c;
    } catch (const nlohmann::json::exception& e) {
        throw Error(path, std::string("not a valid scenario.json: ") + e.what());
    }
}

bool isReplayFolder(const std::string& dir) {
    std::error_code ec;
    return fs::is_regular_file(fs::path(dir) / "scenario.json", ec) && !fs::exists(fs::path(dir) / "velodyne", ec);
}

namespace {

class ReplaySequence : public io::ScanSequence {
public:
    ReplaySequence(const std::string& dir, const ScenarioConfig& c)
        : dir_(dir), scenario_(makeScenario(c)), lidar_(scenario_) {}
    std::size_t size() const override { return std::size_t(scenario_.scans()); }
    double time(std::size_t i) const override { return scenario_.scanTime(int(i)); }
    std::string name(std::size_t i) const override { return dir_ + " (simulated scan " + std::to_string(i) + ")"; }
    PointCloud load(std::size_t i) const override { return lidar_.scan(int(i)); }

private:
    std::string dir_;
    Scenario scenario_;
    LidarSimulator lidar_;
};

}  // namespace

std::unique_ptr<io::ScanSequence> openReplay(const std::string& dir) {
    return std::make_unique<ReplaySequence>(dir, readScenarioConfig(dir));
}

}  // namespace ndtslam::sim
