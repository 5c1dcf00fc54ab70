#include "ndtslam/io/gnss_io.hpp"

#include <GeographicLib/LocalCartesian.hpp>
#include <cmath>
#include <fstream>
#include <sstream>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"

namespace ndtslam::io {

GnssColumns parseGnssColumns(const std::string& spec) {
    GnssColumns c;
    std::stringstream ss(spec);
    std::string item;
    auto bad = [&](const std::string& why) { return Error("--gt-columns", "'" + item + "': " + why); };
    while (std::getline(ss, item, ',')) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) throw bad("expected name=field");
        const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
        int first = -1, last = -1;
        char dash = 0;
        std::istringstream vs(value);
        if (!(vs >> first) || first < 0) throw bad("field must be a 0-based number");
        if (vs >> dash) {
            if (dash != '-' || !(vs >> last) || last != first + 2)
                throw bad("a range must span three fields (degrees-minutes-seconds), e.g. 3-5");
        }
        const int nfields = last < 0 ? 1 : 3;
        if (nfields == 3 && name != "lat" && name != "lon")
            throw bad("only lat and lon may span degrees, minutes, seconds");
        if (name == "time") c.time = first;
        else if (name == "lat") c.lat = first, c.lat_fields = nfields;
        else if (name == "lon") c.lon = first, c.lon_fields = nfields;
        else if (name == "h") c.h = first;
        else if (name == "roll") c.roll = first;
        else if (name == "pitch") c.pitch = first;
        else if (name == "heading") c.heading = first;
        else if (name == "sd_e") c.sd_e = first;
        else if (name == "sd_n") c.sd_n = first;
        else if (name == "sd_u") c.sd_u = first;
        else if (name == "roll_sd") c.roll_sd = first;
        else if (name == "pitch_sd") c.pitch_sd = first;
        else if (name == "heading_sd") c.heading_sd = first;
        else throw bad("unknown column (expected time, lat, lon, h, roll, pitch, heading, sd_e, "
                       "sd_n, sd_u, roll_sd, pitch_sd, heading_sd)");
    }
    if (c.time < 0 || c.lat < 0 || c.lon < 0 || c.h < 0)
        throw Error("--gt-columns", "needs time, lat, lon and h (e.g. time=0,lat=1,lon=2,h=3)");
    return c;
}

namespace {

double angle(const std::vector<double>& v, int first, int nfields) {
    if (nfields == 1) return v[std::size_t(first)];
    const double d = v[std::size_t(first)], m = v[std::size_t(first) + 1],
                 s = v[std::size_t(first) + 2];
    const double mag = std::abs(d) + m / 60.0 + s / 3600.0;
    return std::signbit(d) ? -mag : mag;
}

}  // namespace

std::vector<GnssFix> readGnssLog(const std::string& path, const GnssColumns& c) {
    std::ifstream f(path);
    if (!f) throw Error(path, "cannot open GNSS/INS log");
    int need = std::max({c.time, c.lat + c.lat_fields - 1, c.lon + c.lon_fields - 1, c.h,
                         c.roll, c.pitch, c.heading, c.sd_e, c.sd_n, c.sd_u, c.roll_sd,
                         c.pitch_sd, c.heading_sd}) + 1;
    std::vector<GnssFix> out;
    std::string line;
    std::vector<double> v;
    for (int no = 1; std::getline(f, line); ++no) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const bool ok = parseNumberLine(line, v) && !v.empty() && int(v.size()) >= need;
        if (!ok) {
            if (out.empty()) continue;  // header lines at the top
            throw Error(path + ":" + std::to_string(no),
                        "expected at least " + std::to_string(need) + " numeric fields");
        }
        GnssFix g;
        g.t = v[std::size_t(c.time)];
        g.lat = angle(v, c.lat, c.lat_fields);
        g.lon = angle(v, c.lon, c.lon_fields);
        g.h = v[std::size_t(c.h)];
        if (std::abs(g.lat) > 90.0 || std::abs(g.lon) > 360.0)
            throw Error(path + ":" + std::to_string(no), "latitude/longitude out of range");
        if (c.roll >= 0) g.roll = v[std::size_t(c.roll)];
        if (c.pitch >= 0) g.pitch = v[std::size_t(c.pitch)];
        if (c.heading >= 0) g.heading = v[std::size_t(c.heading)];
        auto opt = [&](int col, std::optional<double>& field) {
            if (col >= 0) field = v[std::size_t(col)];
        };
        opt(c.sd_e, g.sd_e), opt(c.sd_n, g.sd_n), opt(c.sd_u, g.sd_u);
        opt(c.roll_sd, g.roll_sd), opt(c.pitch_sd, g.pitch_sd), opt(c.heading_sd, g.heading_sd);
        if (!out.empty() && !(g.t > out.back().t))
            throw Error(path + ":" + std::to_string(no), "time does not increase");
        out.push_back(g);
    }
    if (out.empty()) throw Error(path, "no GNSS fixes found (check --gt-columns)");
    return out;
}

Trajectory gnssToEnu(const std::vector<GnssFix>& fixes, const std::optional<Geodetic>& origin,
                     Geodetic* used_origin) {
    Geodetic o = origin.value_or(Geodetic{fixes.front().lat, fixes.front().lon, fixes.front().h});
    if (used_origin) *used_origin = o;
    const GeographicLib::LocalCartesian enu(o.lat, o.lon, o.h);  // WGS84
    Trajectory out;
    out.reserve(fixes.size());
    for (const GnssFix& g : fixes) {
        StampedPose p;
        p.t = g.t;
        double x = 0, y = 0, z = 0;
        enu.Forward(g.lat, g.lon, g.h, x, y, z);
        p.T.translation() = Eigen::Vector3d(x, y, z);
        if (g.heading) {
            // INS heading: clockwise from north; ENU yaw: counter-clockwise from east.
            const double yaw = deg2rad(90.0 - *g.heading);
            p.T.linear() = poseFromXYZRPY(0, 0, 0, deg2rad(g.roll.value_or(0.0)),
                                          deg2rad(g.pitch.value_or(0.0)), yaw)
                               .linear();
        }
        out.push_back(p);
    }
    return out;
}

}  // namespace ndtslam::io
