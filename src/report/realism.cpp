// The simulator checked against real scans: the demo's `realism` comparison of KITTI 00 with
// the kitti-residential street, as a table on the page and in study.md.
#include <cmath>

#include "common.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/eval/realism.hpp"

namespace ndtslam::report::detail {

namespace {

std::string median(const json& spread) {
    const json m = spread.value("median", json());
    return eval::formatStatistic(m.is_number() ? m.get<double>() : std::nan(""));
}

// "yes" or "no" for a row with a tolerance, "" for an informational one.
std::string verdict(const json& row) {
    if (row.value("tolerance", std::string()).empty()) return "";
    return row.value("within", false) ? "yes" : "no";
}

}  // namespace

std::string realismSection(const std::string& path, json& summary) {
    if (path.empty()) return "";
    const json rows = parseJsonFile(path);
    if (!rows.is_array()) throw Error(path, "is not a realism.json (an array of statistics)");
    int within = 0, checked = 0;
    std::string h =
        "<h2>The simulator against real scans</h2>\n<p>KITTI 00 (the included frames from 13 on, "
        "where the scans do not contradict the reference; HDL-64E) "
        "against the simulated <code>kitti-residential</code> street with the same sensor, both "
        "at 0.2 m voxels (<code>ndtslam realism</code>; docs/simulator.md says what each "
        "statistic is). The tolerances are set, not fitted to the simulator's "
        "results.</p>\n<table><tr><th>statistic (median per scan or step)</th><th>KITTI</th>"
        "<th>simulated</th><th>tolerance</th><th>within</th></tr>\n";
    for (const json& r : rows) {
        const std::string tol = r.value("tolerance", std::string());
        if (!tol.empty()) ++checked, within += r.value("within", false);
        h += "<tr><td>" + esc(r.value("statistic", std::string())) + "</td><td>" +
             median(r["real"]) + "</td><td>" + median(r["simulated"]) + "</td><td>" + esc(tol) +
             "</td><td>" + verdict(r) + "</td></tr>\n";
    }
    h += "</table>\n<p>" + std::to_string(within) + " of " + std::to_string(checked) +
         " statistics within their tolerance.</p>\n";
    summary["realism"] = {{"rows", rows}, {"within", within}, {"checked", checked}};
    return h;
}

std::string realismMarkdown(const json& realism) {
    if (!realism.is_object()) return "";
    std::string h = R"(
## The simulator against real scans

KITTI 00 (the included frames from 13 on, where the scans do not contradict the reference)
against the simulated `kitti-residential` street, both with the HDL-64E at 0.2 m voxels;
tolerances fixed beforehand (docs/simulator.md).

| statistic (median) | KITTI | simulated | tolerance | within |
|---|---:|---:|---:|---|
)";
    for (const json& r : realism["rows"])
        h += "| " + r.value("statistic", std::string()) + " | " + median(r["real"]) + " | " +
             median(r["simulated"]) + " | " + r.value("tolerance", std::string()) + " | " +
             verdict(r) + " |\n";
    return h + "\n" + realism["within"].dump() + " of " + realism["checked"].dump() +
           " statistics within their tolerance.\n";
}

}  // namespace ndtslam::report::detail
