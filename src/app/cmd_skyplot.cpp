// `ndtslam skyplot`: mask elevation per azimuth from 3D building models (eq 13) and the degree of
// urbanization (eq 14) at a point or along a trajectory.
#include <cmath>
#include <algorithm>
#include <iomanip>
#include <map>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/se3.hpp"
#include "ndtslam/io/trajectory_io.hpp"
#include "ndtslam/urban/buildings_io.hpp"
#include "ndtslam/io/files.hpp"

namespace ndtslam::app {

namespace {

struct SkyplotOptions {
    std::string buildings, at, at_llh, trajectory, origin, out;
    std::string height_field = "height", height_from, ground_field, crs;
    double default_height = NAN, ground = 0.0, step = urban::SkyplotConfig{}.azimuth_step_deg;
    double sparse_max = urban::SkyplotConfig{}.sparse_max_deg, suburban_max = urban::SkyplotConfig{}.suburban_max_deg;
    bool quiet = false;
};

// Polar plot like the paper's Figure 3: north up, azimuth clockwise, elevation 90 at the
// centre; the blocked sky between the horizon and the mask is shaded.
std::string skyplotSvg(const std::vector<double>& mask, double step, const std::string& title) {
    const double R = 180.0, cx = 220.0, cy = 220.0;
    std::ostringstream s;
    s << std::fixed << std::setprecision(2);
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"440\" height=\"460\" viewBox=\"0 0 440 460\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    // Shaded blockage: the horizon circle and the mask curve, even-odd filled.
    s << "<path fill=\"#7f8c8d\" fill-opacity=\"0.6\" fill-rule=\"evenodd\" stroke=\"#2c3e50\" d=\"M " << cx << ' '
      << cy - R << " A " << R << ' ' << R << " 0 1 1 " << cx - 0.01 << ' ' << cy - R << " Z M";
    for (std::size_t k = 0; k < mask.size(); ++k) {
        const double az = deg2rad(double(k) * step), r = R * (1.0 - mask[k] / 90.0);
        s << ' ' << cx + r * std::sin(az) << ' ' << cy - r * std::cos(az);
    }
    s << " Z\"/>\n";
    for (int el : {0, 30, 60}) {
        const double r = R * (1.0 - el / 90.0);
        s << "<circle cx=\"" << cx << "\" cy=\"" << cy << "\" r=\"" << r
          << "\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"3,3\"/>\n"
          << "<text x=\"" << cx + 3 << "\" y=\"" << cy - r + 12 << "\" font-size=\"10\" fill=\"#555\">" << el << "°</text>\n";
    }
    const char* labels[] = {"N", "E", "S", "W"};
    for (int q = 0; q < 4; ++q) {
        const double az = deg2rad(90.0 * q);
        s << "<text x=\"" << cx + (R + 14) * std::sin(az) - 5 << "\" y=\"" << cy - (R + 14) * std::cos(az) + 5
          << "\" font-size=\"14\">" << labels[q] << "</text>\n";
    }
    s << "<text x=\"10\" y=\"450\" font-size=\"13\">" << title << "</text>\n</svg>\n";
    return s.str();
}

// Urbanization along the route (deg over time) with the class thresholds.
std::string routeSvg(const std::vector<double>& t, const std::vector<double>& u, double lo, double hi) {
    const double W = 600, H = 260, L = 50, B = 30;
    const double t0 = t.front(), t1 = std::max(t.back(), t0 + 1e-9);
    double umax = std::max(60.0, *std::max_element(u.begin(), u.end()) * 1.1);
    auto X = [&](double x) { return L + (x - t0) / (t1 - t0) * (W - L - 10); };
    auto Y = [&](double y) { return H - B - y / umax * (H - B - 10); };
    std::ostringstream s;
    s << std::fixed << std::setprecision(2);
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (double th : {lo, hi})
        s << "<line x1=\"" << L << "\" x2=\"" << W - 10 << "\" y1=\"" << Y(th) << "\" y2=\"" << Y(th)
          << "\" stroke=\"#c0392b\" stroke-dasharray=\"4,3\"/>\n<text x=\"" << W - 60 << "\" y=\"" << Y(th) - 3
          << "\" font-size=\"10\" fill=\"#c0392b\">" << th << "°</text>\n";
    s << "<polyline fill=\"none\" stroke=\"#2471a3\" stroke-width=\"1.5\" points=\"";
    for (std::size_t i = 0; i < t.size(); ++i) s << X(t[i]) << ',' << Y(u[i]) << ' ';
    s << "\"/>\n<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - 10 << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
      << "<line x1=\"" << L << "\" y1=\"10\" x2=\"" << L << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
      << "<text x=\"" << W / 2 - 40 << "\" y=\"" << H - 5 << "\" font-size=\"12\">time (s)</text>\n"
      << "<text x=\"5\" y=\"20\" font-size=\"12\">ℶ (deg)</text>\n</svg>\n";
    return s.str();
}

urban::BuildingReadOptions buildingOptions(const SkyplotOptions& o) {
    urban::BuildingReadOptions bo;
    bo.height_field = o.height_field;
    if (std::isfinite(o.default_height)) bo.default_height = o.default_height;
    if (!o.height_from.empty()) {
        if (o.height_from != "z") throw Error("--height-from", "only 'z' (the geometry's own Z) is supported");
        bo.height_from_z = true;
    }
    bo.ground_field = o.ground_field;
    bo.ground = o.ground;
    bo.crs = o.crs;
    return bo;
}

std::optional<io::Geodetic> originOf(const SkyplotOptions& o) {
    if (o.origin.empty() && o.at_llh.empty()) return std::nullopt;
    const auto v = o.origin.empty() ? parseNumberList("--at-llh", o.at_llh, 3) : parseNumberList("--origin", o.origin, 3);
    return io::Geodetic{v[0], v[1], v[2]};
}

// The receivers in ENU (z relative to the origin's height) with their times, read before the
// buildings (fail fast).
void receivers(const SkyplotOptions& o, std::vector<double>& times, std::vector<Eigen::Vector3d>& rx) {
    if (!o.at.empty()) {
        const auto v = parseNumberList("--at", o.at, 3);
        rx.emplace_back(v[0], v[1], v[2]), times.push_back(0.0);
    } else if (!o.at_llh.empty()) {
        rx.emplace_back(0.0, 0.0, 0.0), times.push_back(0.0);
    } else {
        for (const auto& p : io::readTum(o.trajectory)) rx.push_back(p.T.translation()), times.push_back(p.t);
    }
}

nlohmann::ordered_json summaryJson(const urban::RouteSkyplot& r, const urban::SkyplotConfig& sc, std::size_t buildings,
                                   const io::Geodetic& used) {
    nlohmann::ordered_json j;
    j["urbanization_deg"] = r.mean_urbanization;
    j["class"] = r.mean_class;
    j["epochs"] = r.urbanization.size();
    j["buildings"] = buildings;
    j["origin"] = {used.lat, used.lon, used.h};
    nlohmann::ordered_json shares;
    for (const char* c : {"sparse", "sub-urban", "dense-urban"}) shares[c] = r.classShare(c);
    j["class_share"] = shares;
    j["thresholds_deg"] = {sc.sparse_max_deg, sc.suburban_max_deg};
    return j;
}

int runSkyplot(const SkyplotOptions& o) {
    const int modes = int(!o.at.empty()) + int(!o.at_llh.empty()) + int(!o.trajectory.empty());
    if (modes != 1) throw Error("skyplot", "give exactly one of --at, --at-llh, --trajectory");
    if (o.out.empty()) throw Error("--out", "is required");
    urban::SkyplotConfig sc;
    sc.azimuth_step_deg = o.step;
    sc.sparse_max_deg = o.sparse_max;
    sc.suburban_max_deg = o.suburban_max;
    if (!(sc.sparse_max_deg < sc.suburban_max_deg)) throw Error("--sparse-max", "must be below --suburban-max");
    const urban::BuildingReadOptions bo = buildingOptions(o);
    const std::optional<io::Geodetic> origin = originOf(o);
    std::vector<double> times;
    std::vector<Eigen::Vector3d> rx;
    receivers(o, times, rx);
    std::vector<std::string> warnings;
    io::Geodetic used{};
    const std::vector<urban::Building> b = urban::readBuildings(o.buildings, bo, origin, &used, &warnings);
    for (const auto& w : warnings) std::cerr << "ndtslam: warning: " << w << "\n";
    // Building tops are absolute; the receiver's ENU z is relative to the origin's height.
    std::vector<Eigen::Vector3d> absolute = rx;
    for (Eigen::Vector3d& p : absolute) p.z() += used.h;
    const urban::RouteSkyplot r = urban::routeSkyplot(urban::BuildingIndex(b), absolute, sc);
    std::ostringstream ucsv, scsv;
    ucsv << std::setprecision(10) << "t,x,y,z,urbanization_deg,class\n";
    for (std::size_t i = 0; i < rx.size(); ++i)
        ucsv << times[i] << ',' << rx[i].x() << ',' << rx[i].y() << ',' << rx[i].z() << ',' << r.urbanization[i] << ','
             << r.classes[i] << '\n';
    scsv << "azimuth_deg,elevation_deg\n" << std::setprecision(8);
    for (std::size_t k = 0; k < r.mean_mask.size(); ++k)
        scsv << double(k) * sc.azimuth_step_deg << ',' << r.mean_mask[k] << '\n';
    std::ostringstream title;
    title << std::fixed << std::setprecision(1) << "mean mask elevation " << r.mean_urbanization << "° ("
          << r.mean_class << ")" << (rx.size() > 1 ? ", mean over the route" : "");
    std::vector<std::pair<std::string, std::string>> files = {
        {"skyplot.csv", scsv.str()},
        {"urbanization.csv", ucsv.str()},
        {"summary.json", summaryJson(r, sc, b.size(), used).dump(2) + "\n"},
        {"skyplot.svg", skyplotSvg(r.mean_mask, sc.azimuth_step_deg, title.str())}};
    if (rx.size() > 1)
        files.push_back({"urbanization.svg", routeSvg(times, r.urbanization, sc.sparse_max_deg, sc.suburban_max_deg)});
    io::writeFilesAtomically(o.out, files);
    if (!o.quiet)
        std::cout << "urbanization " << std::fixed << std::setprecision(2) << r.mean_urbanization
                  << " deg: " << r.mean_class << " (" << b.size() << " buildings, " << rx.size() << " epochs)\n";
    return 0;
}

}  // namespace

Action addSkyplotCommand(CLI::App& app) {
    auto o = std::make_shared<SkyplotOptions>();
    CLI::App* sub = app.add_subcommand("skyplot", "Degree of urbanization from building models (eq 13-14)");
    sub->add_option("--buildings", o->buildings, "footprints with heights: any OGR vector format")->required();
    sub->add_option("--at", o->at, "receiver x,y,z in the ENU frame of --origin (m)");
    sub->add_option("--at-llh", o->at_llh, "receiver lat,lon,h (deg, deg, m)");
    sub->add_option("--trajectory", o->trajectory, "TUM trajectory in the ENU frame of --origin");
    sub->add_option("--origin", o->origin, "ENU origin lat,lon,h (default: --at-llh, else the first building vertex at h 0)");
    sub->add_option("--out", o->out, "output folder")->required();
    sub->add_option("--height-field", o->height_field, "height attribute (default height; else building:levels x 3 m)");
    sub->add_option("--default-height", o->default_height, "height for buildings without one (warns)");
    sub->add_option("--height-from", o->height_from, "z: roof altitude from the geometry's Z (KML models)");
    sub->add_option("--ground-field", o->ground_field, "ground elevation attribute (m)");
    sub->add_option("--ground", o->ground, "ground elevation in the receiver's datum (default 0)");
    sub->add_option("--crs", o->crs, "EPSG:NNNN for files that do not name their CRS");
    sub->add_option("--azimuth-step", o->step, "deg")->capture_default_str();
    sub->add_option("--sparse-max", o->sparse_max, "class threshold, deg")->capture_default_str();
    sub->add_flag("--quiet", o->quiet, "no summary line on stdout");
    sub->add_option("--suburban-max", o->suburban_max, "class threshold, deg")->capture_default_str();
    return [o] { return runSkyplot(*o); };
}

}  // namespace ndtslam::app
