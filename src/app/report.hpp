#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ndtslam::app {

// One scenario's finished outputs, as `ndtslam demo` lays them out under its folder.
struct ReportScenario {
    std::string name;            // preset name, or "kitti00" for the shipped real sequence
    std::string dir;             // holds sim/, run-paper/, run-default/, eval-*/, skyplot/
    bool simulated = true;
};

// One fit of the calibration study: `calibrate --json` of drives with the fit seeds, held out
// on the others.
struct ReportCalibration {
    std::string fit_seeds, held_seeds, json;
    double drive_s = 0.0;  // each drive's length
    std::string run_json;  // one study drive's run.json: the radius it shipped with
};

// j[key] (or j[key][sub]) when it is a number, else NaN: for summary files whose fields may be
// missing or null (shared by the demo report and batch aggregation).
double jsonNumber(const nlohmann::ordered_json& j, const std::string& key, const std::string& sub = "");

// Writes DIR/report.html (self-contained, plots as inline SVG from gnuplot, or tables only
// with a warning when gnuplot is missing) and DIR/summary.json; returns the summary.
// `published` is the paper's Tables 2-7 (tests/data/paper/published_tables.csv).
nlohmann::ordered_json writeReport(const std::string& dir, const std::vector<ReportScenario>& scenarios,
                                   const std::vector<ReportCalibration>& calibration, const std::string& published, bool quick,
                                   std::vector<std::string>* warnings);

}  // namespace ndtslam::app
