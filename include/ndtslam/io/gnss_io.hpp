#pragma once
#include <optional>
#include <string>
#include <vector>

#include "ndtslam/io/trajectory_io.hpp"

namespace ndtslam::io {

// Where each quantity sits in a GNSS/INS text log: 0-based fields (split on commas and/or
// whitespace). lat/lon may span three fields (degrees, minutes, seconds; sign on the degrees).
struct GnssColumns {
    int time = -1;
    int lat = -1, lat_fields = 1;
    int lon = -1, lon_fields = 1;
    int h = -1;
    int roll = -1, pitch = -1, heading = -1;  // degrees; heading clockwise from north
    // Optional standard deviations (m, deg) as SPAN / Inertial Explorer export them.
    int sd_e = -1, sd_n = -1, sd_u = -1, roll_sd = -1, pitch_sd = -1, heading_sd = -1;
};
// Parses "time=0,lat=1,lon=2,h=3[,roll=,pitch=,heading=][,sd_e=,sd_n=,sd_u=][,roll_sd=,
// pitch_sd=,heading_sd=]", "lat=3-5" for degrees, minutes, seconds over three fields.
GnssColumns parseGnssColumns(const std::string& spec);

struct GnssFix {
    double t = 0.0;
    double lat = 0.0, lon = 0.0, h = 0.0;  // deg, deg, m (ellipsoidal)
    std::optional<double> roll, pitch, heading;  // deg
    std::optional<double> sd_e, sd_n, sd_u, roll_sd, pitch_sd, heading_sd;
};

// Lines at the top that do not parse are headers and skipped; an unparsable line after the
// first fix is an error naming the file and line.
std::vector<GnssFix> readGnssLog(const std::string& path, const GnssColumns& columns);

struct Geodetic {
    double lat = 0.0, lon = 0.0, h = 0.0;
};
// Fixes -> local ENU poses (x east, y north, z up) about `origin` (default: the first fix),
// via GeographicLib. With roll/pitch/heading the orientation is set (heading clockwise from
// north, as INS report it), else identity.
Trajectory gnssToEnu(const std::vector<GnssFix>& fixes, const std::optional<Geodetic>& origin,
                     Geodetic* used_origin = nullptr);

}  // namespace ndtslam::io
