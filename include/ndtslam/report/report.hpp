#pragma once
// The study's report: report.html and summary.json from the finished outputs of `ndtslam demo`
// (runs, evaluations, skyplots, calibration fits), the paper's tables beside ours.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ndtslam::report {

// One scenario's finished outputs, as `ndtslam demo` lays them out under its folder.
struct Scenario {
    std::string name;  // preset name, or "kitti00" for the shipped real sequence
    std::string dir;   // holds sim/, run-paper/, run-default/, eval-*/, skyplot/
    bool simulated = true;
};

// One fit of the calibration study: `calibrate --json` of drives with the fit seeds, held out
// on the others.
struct CalibrationFit {
    std::string fit_seeds, held_seeds, json;
    double drive_s = 0.0;  // each drive's length
    std::string run_json;  // one study drive's run.json: the radius it shipped with
};

struct Study {
    std::vector<Scenario> scenarios;
    std::vector<CalibrationFit> calibration;
    std::string published;  // the paper's Tables 2-7 (data/paper/published_tables.csv)
    bool quick = false;     // shortened drives: say so on the page
    std::string realism;    // `realism --out` realism.json of the simulator's check ("": none)
};

// j[key] (or j[key][sub]) when it is a number, else NaN: for summary files whose fields may be
// missing or null.
double jsonNumber(const nlohmann::ordered_json& j, const std::string& key,
                  const std::string& sub = "");

// Writes DIR/report.html (self-contained, plots as inline SVG from gnuplot, or tables only
// with a warning when gnuplot is missing), DIR/summary.json, DIR/study.md (the tables as
// Markdown) and the cross-scenario figures DIR/fig14.svg and fig15.svg; returns the summary. Warnings
// are appended to `warnings` (and listed on the page). Throws Error naming a missing or
// broken input file.
nlohmann::ordered_json writeReport(const std::string& dir, const Study& study,
                                   std::vector<std::string>& warnings);

}  // namespace ndtslam::report
