#include "ndtslam/sim/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::sim {

const std::vector<VehicleType>& vehicleTypes() {
    static const std::vector<VehicleType> types = {{"car", 4.5, 1.8, 1.5},
                                                   {"van", 5.3, 2.0, 2.3},
                                                   {"truck", 8.5, 2.5, 3.4},
                                                   {"bus", 11.3, 2.55, 4.5}};
    return types;
}

std::vector<std::string> presetNames() {
    return {"exp1-sparse-normal",  "exp2-sparse-dense",    "exp3-dense-normal",
            "exp4-dense-dense",    "exp5-suburban-normal", "exp6-suburban-dense"};
}

void setDuration(ScenarioConfig& config, double seconds, const std::string& option) {
    if (!(seconds > 0.0) || seconds > 4000.0) throw Error(option, "must be in (0, 4000] seconds");
    config.duration = seconds;
}

ScenarioConfig scenarioPreset(const std::string& name) {
    struct P {
        const char* name;
        Urbanization u;
        bool dense;
        double duration;
    };
    // The paper's experiments 1-6 (sections 4.1-4.4 and the appendix) and their durations.
    static const P presets[] = {{"exp1-sparse-normal", Urbanization::Sparse, false, 395},
                                {"exp2-sparse-dense", Urbanization::Sparse, true, 400},
                                {"exp3-dense-normal", Urbanization::Dense, false, 124},
                                {"exp4-dense-dense", Urbanization::Dense, true, 124},
                                {"exp5-suburban-normal", Urbanization::Suburban, false, 64},
                                {"exp6-suburban-dense", Urbanization::Suburban, true, 64}};
    for (const P& p : presets) {
        if (name != p.name) continue;
        ScenarioConfig c;
        c.name = p.name;
        c.urbanization = p.u;
        c.dense_traffic = p.dense;
        c.duration = p.duration;
        // Street speeds: 50 km/h on open roads, 40 in sub-urban and 30 in dense streets; rush
        // hour traffic moves at about half of that.
        const double kmh = p.u == Urbanization::Sparse ? 50 : p.u == Urbanization::Suburban ? 40 : 30;
        c.speed_max = kmh / 3.6 * (p.dense ? 0.55 : 1.0);
        c.vehicles_min = p.dense ? 8 : 2;
        c.vehicles_max = p.dense ? 12 : 5;
        c.bus_share = p.dense ? 0.2 : 0.08;
        // RTK/INS degrades between tall buildings (INS bridging through signal blockage).
        c.gnss_sd_horizontal = p.u == Urbanization::Sparse ? 0.02 : p.u == Urbanization::Suburban ? 0.04 : 0.10;
        c.gnss_sd_vertical = 1.5 * c.gnss_sd_horizontal;
        return c;
    }
    if (name == kRealismScenario) {
        ScenarioConfig c;
        c.name = name;
        c.urbanization = Urbanization::Sparse;
        c.street = "residential";
        c.duration = 60;
        c.speed_max = 40 / 3.6;
        c.vehicles_min = 1, c.vehicles_max = 3;
        c.lidar = lidarPreset("hdl64e");
        return c;
    }
    std::string list;
    for (const auto& n : presetNames()) list += (list.empty() ? "" : ", ") + n;
    list += std::string(", ") + kRealismScenario;
    throw Error("--scenario", "unknown scenario '" + name + "' (expected one of " + list + ")");
}

// ---------------------------------------------------------------- poses
// The knot segment [knot_t[i], knot_t[i + 1]) holding t, for t inside the knots.
static std::size_t knotSegment(const std::vector<double>& knot_t, double t) {
    return std::size_t(std::upper_bound(knot_t.begin(), knot_t.end(), t) - knot_t.begin()) - 1;
}

double Scenario::egoS(double t) const {
    if (t <= knot_t.front()) return knot_s.front();
    if (t >= knot_t.back()) return knot_s.back();
    const std::size_t i = knotSegment(knot_t, t);
    const double f = (t - knot_t[i]) / std::max(1e-12, knot_t[i + 1] - knot_t[i]);
    return knot_s[i] + f * (knot_s[i + 1] - knot_s[i]);
}

double Scenario::egoSpeed(double t) const {
    if (t <= knot_t.front() || t >= knot_t.back()) return 0.0;
    const std::size_t i = knotSegment(knot_t, t);
    return (knot_s[i + 1] - knot_s[i]) / std::max(1e-12, knot_t[i + 1] - knot_t[i]);
}

// A vehicle rests on its four wheels (a passenger car's 2.7 m wheelbase and 1.6 m track): its
// pitch and roll come from the road's heights under them, so that crossing another street's
// camber tilts it over a wheelbase's travel, not at once.
Eigen::Isometry3d Scenario::poseOnRoute(double s, double lateral, bool reversed) const {
    constexpr double kHalfWheelbase = 1.35, kHalfTrack = 0.8;
    double h = 0.0;
    const Eigen::Vector2d p = city.route.at(s, lateral, &h);
    const double yaw = reversed ? h + kPi : h;
    const Eigen::Vector2d f(std::cos(yaw), std::sin(yaw)), l(-f.y(), f.x());
    auto height = [&](double ahead, double left) {
        const Eigen::Vector2d q = p + ahead * f + left * l;
        return city.groundHeight(q.x(), q.y());
    };
    const double fl = height(kHalfWheelbase, kHalfTrack), fr = height(kHalfWheelbase, -kHalfTrack);
    const double rl = height(-kHalfWheelbase, kHalfTrack), rr = height(-kHalfWheelbase, -kHalfTrack);
    const double slope_f = (fl + fr - rl - rr) / (4.0 * kHalfWheelbase);
    const double slope_l = (fl + rl - fr - rr) / (4.0 * kHalfTrack);
    return poseFromXYZRPY(p.x(), p.y(), (fl + fr + rl + rr) / 4.0, std::atan(slope_l),
                          -std::atan(slope_f), yaw);
}

static constexpr double kEgoLateral = 1.75;  // left lane centre (Hong Kong drives on the left)

Eigen::Isometry3d Scenario::egoPose(double t) const {
    return poseOnRoute(egoS(t), kEgoLateral, false) * ride.pose(t, egoSpeed(t));
}

static double laneAt(const Actor& a, double t) {
    if (t <= a.t_change) return a.lateral;
    if (t >= a.t_change + 4.0) return a.lateral_to;
    const double f = 0.5 - 0.5 * std::cos(kPi * (t - a.t_change) / 4.0);
    return a.lateral + f * (a.lateral_to - a.lateral);
}

static double actorS(const Scenario& sc, const Actor& a, double t) {
    if (a.kind == Actor::Kind::Oncoming) return a.s0 - a.speed * (t - a.t0);
    const double se = sc.egoS(t);
    return se + a.gap + a.amplitude * std::sin(2.0 * kPi * se / a.wavelength + a.phase);
}

bool Scenario::actorExists(std::size_t k, double t) const {
    const Actor& a = actors[k];
    if (t < a.t0 || t > a.t_end) return false;
    const double s = actorS(*this, a, t);
    return s >= 0.0 && s <= city.route.length();
}

Eigen::Isometry3d Scenario::actorPose(std::size_t k, double t) const {
    const Actor& a = actors[k];
    return poseOnRoute(actorS(*this, a, t), laneAt(a, t), a.kind == Actor::Kind::Oncoming || a.lateral < -6.0);
}

bool Scenario::actorMoving(std::size_t k, double t) const {
    const Actor& a = actors[k];
    return std::abs(actorS(*this, a, t + 0.05) - actorS(*this, a, t - 0.05)) / 0.1 > 0.5;
}

int Scenario::parkedAround(double t) const {
    const Eigen::Vector2d e = lidarPose(t).translation().head<2>();
    return int(std::count_if(city.parked_cars.begin(), city.parked_cars.end(), [&](const Eigen::Vector2d& p) {
        return (p - e).norm() <= config.count_radius;
    }));
}

int Scenario::vehiclesAround(double t, int* moving) const {
    const Eigen::Vector2d e = lidarPose(t).translation().head<2>();
    int n = 0, m = 0;
    for (std::size_t k = 0; k < actors.size(); ++k) {
        if (!actorExists(k, t)) continue;
        if ((actorPose(k, t).translation().head<2>() - e).norm() > config.count_radius) continue;
        ++n;
        m += actorMoving(k, t) ? 1 : 0;
    }
    if (moving) *moving = m;
    return n;
}

// ---------------------------------------------------------------- building the scenario
namespace {

// Speed profile along the route (limits: speed_max, 1.5 m/s^2 lateral in curves, 0 at stops;
// 1 m/s^2 acceleration, 2 m/s^2 braking), as time knots of the arc length.
void driveProfile(Scenario& sc, Rng& rng) {
    const Path& path = sc.city.route;
    const std::size_t n = path.xy.size();
    const double ds = path.step;
    std::vector<double> v(n), lim(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double k = std::abs(path.curvature[i]);
        lim[i] = std::min(sc.config.speed_max, k > 1e-6 ? std::sqrt(1.5 / k) : 1e9);
    }
    std::vector<std::size_t> stops;
    for (double s : sc.city.stop_s) {
        const std::size_t i = std::size_t(std::lround(s / ds));
        if (i > 0 && i < n) lim[i] = 0.0, stops.push_back(i);
    }
    // The ego starts at rest 60 m into the route, so vehicles behind it have road too.
    const std::size_t i0 = std::size_t(60.0 / ds);
    if (i0 + 2 >= n) throw Error("sim scenario", "route too short");
    lim[i0] = 0.0;
    v[i0] = 0.0;
    for (std::size_t i = i0 + 1; i < n; ++i) v[i] = std::min(lim[i], std::sqrt(v[i - 1] * v[i - 1] + 2.0 * 1.0 * ds));
    for (std::size_t i = n - 1; i-- > i0;) v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2.0 * 2.0 * ds));
    sc.knot_t = {0.0};
    sc.knot_s = {double(i0) * ds};
    double t = 0.0;
    std::size_t next_stop = 0;
    while (next_stop < stops.size() && stops[next_stop] <= i0) ++next_stop;
    for (std::size_t i = i0; i + 1 < n && t < sc.config.duration + 2.0; ++i) {
        t += 2.0 * ds / std::max(0.05, v[i] + v[i + 1]);
        sc.knot_t.push_back(t);
        sc.knot_s.push_back(double(i + 1) * ds);
        if (next_stop < stops.size() && stops[next_stop] == i + 1) {
            t += rng.uniform(4.0, 12.0);  // red light
            sc.knot_t.push_back(t);
            sc.knot_s.push_back(double(i + 1) * ds);
            ++next_stop;
        }
    }
    if (t < sc.config.duration + 1.0) throw Error("sim scenario", "route too short for the duration");
}

int pickType(Rng& rng, double bus_share) {
    const double u = rng.uniform();
    if (u < bus_share) return 3;
    if (u < bus_share + 0.08) return 2;
    if (u < bus_share + 0.23) return 1;
    return 0;
}

// One try at the platoon: vehicles_min vehicles within +-16 m (jam: +-19 m) of the ego along
// the route (inside the count radius in curves too), in both lanes, bumper gaps >= 1.5 m
// (jam: 1 m), packed front to back in alternating lanes with random slack (little in a jam).
// Empty when they do not fit; `occupied` gets each lane's [from, to] stretches.
std::vector<Actor> packPlatoon(const ScenarioConfig& cfg, Rng& rng, double amp,
                               std::vector<std::pair<double, double>> (&occupied)[2]) {
    const auto& types = vehicleTypes();
    const double lanes[2] = {kEgoLateral, kEgoLateral + 3.5};
    const double span = cfg.dense_traffic ? 19.0 : 16.0;
    std::vector<Actor> placed;
    occupied[0] = {{-2.5, 2.5}};  // the ego (a car)
    occupied[1].clear();
    const double clearance = (cfg.dense_traffic ? 1.0 : 1.5) + 2.0 * amp, slack = cfg.dense_traffic ? 1.5 : 14.0;
    double cursor[2] = {-span - clearance, -span - clearance};
    int lane = rng.integer(0, 1);
    for (int v = 0; v < cfg.vehicles_min; ++v) {
        bool ok = false;
        for (int tries = 0; tries < 4 && !ok; ++tries, lane = 1 - lane) {
            Actor a;
            a.type = tries < 2 ? pickType(rng, cfg.bus_share) : 0;
            const double half = types[std::size_t(a.type)].length / 2.0;
            double g = cursor[lane] + clearance + rng.uniform(0.0, slack) + half;
            if (lane == 0 && g - half - clearance < 2.5 && g + half + clearance > -2.5)
                g = 2.5 + clearance + half + rng.uniform(0.0, slack / 2);  // past the ego
            if (g + half > span) continue;
            a.kind = Actor::Kind::Platoon;
            a.gap = g, a.amplitude = amp, a.wavelength = rng.uniform(60.0, 200.0);
            a.phase = rng.uniform(0.0, 2.0 * kPi);
            a.lateral = a.lateral_to = lanes[lane];
            occupied[lane].push_back({g - half, g + half});
            cursor[lane] = g + half;
            placed.push_back(a);
            ok = true;
        }
        if (!ok) return {};
    }
    return placed;
}

// Lane changes (normal traffic): into the other lane when its stretch is free.
void changeLanes(const ScenarioConfig& cfg, Rng& rng, double amp, std::vector<Actor>& placed,
                 std::vector<std::pair<double, double>> (&occupied)[2]) {
    const auto& types = vehicleTypes();
    const double lanes[2] = {kEgoLateral, kEgoLateral + 3.5};
    for (Actor& a : placed) {
        if (!rng.chance(0.5)) continue;
        const int from = a.lateral == lanes[0] ? 0 : 1, to = 1 - from;
        const double half = types[std::size_t(a.type)].length / 2.0;
        bool free = true;
        for (const auto& [lo, hi] : occupied[to])
            free = free && (a.gap + half + 2.0 * amp + 1.5 < lo || a.gap - half - 2.0 * amp - 1.5 > hi);
        if (!free) continue;
        a.lateral_to = lanes[to];
        a.t_change = rng.uniform(0.1, 0.9) * cfg.duration;
        occupied[to].push_back({a.gap - half, a.gap + half});
    }
}

void placePlatoon(Scenario& sc, Rng& rng) {
    const ScenarioConfig& cfg = sc.config;
    const double amp = cfg.dense_traffic ? 0.2 : 2.0;
    for (int attempt = 0; attempt < 200; ++attempt) {
        std::vector<std::pair<double, double>> occupied[2];
        std::vector<Actor> placed = packPlatoon(cfg, rng, amp, occupied);
        if (int(placed.size()) != cfg.vehicles_min) continue;
        if (!cfg.dense_traffic) changeLanes(cfg, rng, amp, placed, occupied);
        sc.actors = placed;
        break;
    }
    if (int(sc.actors.size()) != cfg.vehicles_min) throw Error("sim traffic", "cannot place the platoon");
}

// Vehicles within the count radius per scan so far; oncoming vehicles are added
// only while the count stays within vehicles_max.
class TrafficBudget {
public:
    explicit TrafficBudget(Scenario& sc) : sc_(sc), count_(std::size_t(sc.scans()), 0) {
        for (int k = 0; k < sc.scans(); ++k) count_[std::size_t(k)] = sc.vehiclesAround(sc.scanTime(k));
    }
    bool tryAdd(const Actor& a) {
        sc_.actors.push_back(a);
        const std::size_t idx = sc_.actors.size() - 1;
        std::vector<int> inside;
        for (int k = 0; k < sc_.scans(); ++k) {
            const double t = sc_.scanTime(k);
            if (!sc_.actorExists(idx, t)) continue;
            const Eigen::Vector2d e = sc_.lidarPose(t).translation().head<2>();
            if ((sc_.actorPose(idx, t).translation().head<2>() - e).norm() <= sc_.config.count_radius)
                inside.push_back(k);
        }
        for (int k : inside)
            if (count_[std::size_t(k)] + 1 > sc_.config.vehicles_max) {
                sc_.actors.pop_back();
                return false;
            }
        for (int k : inside) ++count_[std::size_t(k)];
        return true;
    }

private:
    Scenario& sc_;
    std::vector<int> count_;
};

// Oncoming traffic: Poisson arrivals per lane, spawned 120 m ahead of the ego.
void addOncoming(Scenario& sc, Rng& rng, TrafficBudget& budget) {
    const ScenarioConfig& cfg = sc.config;
    const double headway = cfg.dense_traffic ? 2.5 : 6.0;
    for (int lane = 0; lane < 2; ++lane) {
        double last_s0 = -1e9, last_t0 = -1e9, last_v = 0;
        for (double t = rng.uniform(0.0, headway); t < cfg.duration; t += -headway * std::log(1.0 - rng.uniform())) {
            Actor a;
            a.kind = Actor::Kind::Oncoming;
            a.type = pickType(rng, cfg.bus_share);
            a.speed = cfg.speed_max * rng.uniform(0.7, 1.1);
            a.lateral = a.lateral_to = -(kEgoLateral + 3.5 * lane);
            a.t0 = t;
            a.s0 = std::min(sc.egoS(t) + 120.0, sc.city.route.length());
            a.t_end = t + 260.0 / std::max(1.0, a.speed);
            // 12 m at least behind the previous vehicle of the lane; one that would catch up
            // follows it at its speed.
            const double gap = a.s0 - (last_s0 - last_v * (t - last_t0));
            if (gap < 12.0) continue;
            if (a.speed > last_v && (gap - 12.0) / (a.speed - last_v) < 260.0 / a.speed) a.speed = last_v;
            if (budget.tryAdd(a)) last_s0 = a.s0, last_t0 = a.t0, last_v = a.speed;
        }
    }
}

}  // namespace

Scenario makeScenario(const ScenarioConfig& cfg) {
    if (!(cfg.duration > 0.0)) throw Error("--duration", "must be positive seconds");
    if (!(cfg.lidar.rate_hz > 0.0) || cfg.lidar.lasers < 1 || cfg.lidar.firings < 8)
        throw Error("sim lidar", "needs a positive rate, >= 1 laser and >= 8 firings");
    Scenario sc;
    sc.config = cfg;
    // The city depends on the urbanization level and seed only, so the normal and dense traffic
    // runs of one level drive the same streets (as experiments 1 and 2 of the paper do).
    if (!cfg.street.empty() && cfg.street != "residential")
        throw Error("sim scenario", "unknown street '" + cfg.street + "' (expected residential)");
    if (!(cfg.camber >= 0.0 && cfg.camber <= 0.1))
        throw Error("--camber", "must be 0-10 percent (road design gives 2.5)");
    CityConfig cc = cfg.street == "residential" ? residentialStreetPreset() : cityPreset(cfg.urbanization);
    cc.camber = cfg.camber;
    const double route = cfg.speed_max * cfg.duration * 1.2 + 400.0;
    sc.city = generateCity(cc, hash64(cfg.seed, std::uint64_t(cfg.urbanization) + 11), route);
    // The mount's yaw, then a tilt about the vehicle's lateral axis (+: tilted up towards the
    // vehicle's front, whose forward axis then lies below the sensor's horizontal plane).
    sc.T_vehicle_lidar = poseFromXYZRPY(0, 0, cfg.lidar.mount_height, 0, -deg2rad(cfg.lidar.mount_pitch_deg), 0) *
                         poseFromXYZRPY(0, 0, 0, 0, 0, deg2rad(cfg.lidar.mount_yaw_deg));
    Rng rng(hash64(cfg.seed, std::uint64_t(cfg.urbanization) + 11, cfg.dense_traffic ? 2 : 1));
    driveProfile(sc, rng);
    sc.ride = Ride(cfg.ride, sc.knot_t.back(), cfg.seed);
    placePlatoon(sc, rng);
    TrafficBudget budget(sc);
    addOncoming(sc, rng, budget);
    return sc;
}

}  // namespace ndtslam::sim
