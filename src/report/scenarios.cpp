// One section a drive: what it is, the paper-layout table beside the published numbers, and
// the figures (trajectory, errors over time, bound against error, skyplot).
#include <filesystem>
#include <cmath>
#include <tuple>

#include "common.hpp"
#include "ndtslam/io/reliability_csv.hpp"

namespace ndtslam::report::detail {

namespace {

std::string paperTable(const std::string& exp, const json& ep, const json& ed, const Published& p) {
    const bool has_pub = p.count(exp) > 0;
    std::string h = "<table><tr><th>metric (mean &plusmn; std)</th>";
    h += std::string(has_pub ? "<th>published (paper)</th>" : "") +
         "<th>ours, paper mode</th><th>ours, default mode</th></tr>\n";
    for (const PaperRow& r : paperRows()) {
        h += std::string("<tr><td>") + r.label + "</td>";
        if (has_pub)
            h += "<td>" +
                 (r.pub_key.empty() ? ""
                                    : meanStdText(publishedValue(p, exp, r, "mean"),
                                                  publishedValue(p, exp, r, "std"), r.prec,
                                                  " &plusmn; ")) +
                 "</td>";
        for (const json* e : {&ep, &ed})
            h += "<td>" + meanStdText(oursValue(*e, r, false), oursValue(*e, r, true), r.prec, " &plusmn; ") +
                 "</td>";
        h += "</tr>\n";
    }
    return h + "</table>\n";
}

json scenarioEntry(const Scenario& s, const json& ep, const json& ed) {
    const json rp = readJson(s.dir + "/run-paper/run.json");
    const json rd = readJson(s.dir + "/run-default/run.json");
    json entry;
    entry["name"] = s.name;
    if (s.simulated) {
        const json sc = readJson(s.dir + "/sim/scenario.json");
        const json sky = readJson(s.dir + "/skyplot/summary.json");
        // value(): a file that lacks a field gives null (n/a in the page), never a missing key.
        entry["urbanization_deg"] = sky.value("urbanization_deg", json());
        entry["class"] = sky.value("class", "n/a");
        entry["traffic_class"] = sc.value("traffic", "n/a");
        entry["mean_vehicles"] = sc.value("mean_vehicles", json());
        entry["duration_s"] = sc.value("duration_s", json());
    } else {
        entry["duration_s"] = ep.value("duration_s", json());
    }
    entry["detected_vehicles"] =
        rd.contains("traffic_mean_vehicles") ? rd["traffic_mean_vehicles"] : json();
    entry["ms_per_scan"] = {{"paper", 1000.0 / jsonNumber(rp, "scans_per_s")},
                            {"default", 1000.0 / jsonNumber(rd, "scans_per_s")}};
    entry["paper_mode"] = ep;
    entry["default_mode"] = ed;
    return entry;
}

std::string intro(const Scenario& s, const json& e) {
    std::string h = "<h2 id='" + esc(s.name) + "'>" + esc(s.name) + "</h2>\n<p>";
    if (s.simulated)
        h += "Simulated, " + num(e["duration_s"], 0) +
             " s; &#x2136;<sub>urban</sub> = " + num(e["urbanization_deg"], 1) + "&deg; (" +
             esc(e["class"].get<std::string>()) + "); traffic " +
             esc(e["traffic_class"].get<std::string>()) + ", " + num(e["mean_vehicles"], 1) +
             " vehicles within 25 m on average (detected in the scans: " +
             num(e["detected_vehicles"], 1) + ").";
    else
        h += "Real data: KITTI odometry sequence 00, the first " +
             e["paper_mode"].value("epochs", json()).dump() +
             " scans (CC BY-NC-SA 3.0), against the KITTI ground truth.";
    h += " The table sets the paper's published numbers (where it has this experiment) beside ours "
         "in both modes; "
         "the figures show the trajectory from above, the errors over time, and each mode's bound "
         "against its 3D "
         "error.";
    h += " Run time per scan: paper mode " + num(e["ms_per_scan"]["paper"], 1) +
         " ms, default mode " + num(e["ms_per_scan"]["default"], 1) +
         " ms (including the ray casting of simulated scans).</p>\n";
    return h;
}

std::string figures(const Scenario& s, Plotter& plots) {
    const std::string P = s.dir + "/eval-paper/errors.csv", D = s.dir + "/eval-default/errors.csv";
    const std::string RP = s.dir + "/run-paper/reliability.csv",
                      RD = s.dir + "/run-default/reliability.csv";
    std::string h = plots.figure(
        "Trajectory, top view (Figure 6)", s.name + "-top",
        "set size ratio -1\nset xlabel 'east (m)'\nset ylabel 'north (m)'\nplot '" + P +
            "' every ::1 using 11:12 with lines lw 3 lc rgb 'black' title 'ground truth', '" + P +
            "' every ::1 using 8:9 with lines lw 1.5 lc rgb '#d62728' title 'paper mode', '" + D +
            "' every ::1 using 8:9 with lines lw 1.5 lc rgb '#1f77b4' title 'default mode'\n");
    for (const auto& [mode, file, rel, column, bound] :
         {std::tuple{"paper mode", P, RP, "reliability_m", "reliability C_p sqrt(U)"},
          std::tuple{"default mode", D, RD, "radius95_m", "95 % radius"}}) {
        const std::string tag = s.name + (std::string(mode) == "paper mode" ? "-p" : "-d");
        const std::string col = std::to_string(io::reliabilityColumn(column));
        h += plots.figure(std::string("Errors over time, ") + mode + " (Figure 7)", tag + "-err",
                          "set xlabel 'time (s)'\nset ylabel 'error (m)'\nplot '" + file +
                              "' every ::1 using 1:(abs($2)) with lines title 'lateral', '" + file +
                              "' every ::1 using 1:(abs($3)) with lines title 'longitudinal', '" +
                              file + "' every ::1 using 1:(abs($4)) with lines title 'altitude'\n");
        h += plots.figure(
            std::string("Reliability against the 3D error, ") + mode, tag + "-rel",
            "set xlabel 'time (s)'\nset ylabel 'm'\nset logscale y\nplot '" + file +
                "' every ::1 using 1:($6 > 0 ? $6 : 1/0) with lines lw 2 title '3D error', '" +
                rel + "' every ::2 using 1:(column(" + col + ") > 0 ? column(" + col +
                ") : 1/0) with lines title '" + bound + "'\n");
    }
    return h;
}

// The drive's 3D view (default mode, coloured by its 3D error), when the demo wrote one; the
// report sits two folders above the drive (scenarios/NAME, real/kitti00).
std::string viewLink(const Scenario& s) {
    const std::filesystem::path view = std::filesystem::path(s.dir) / "view" / "view.html";
    std::error_code ec;
    if (!std::filesystem::exists(view, ec)) return "";
    const std::filesystem::path rel = view.lexically_relative(std::filesystem::path(s.dir).parent_path().parent_path());
    return "<p><a href='" + esc(rel.generic_string()) +
           "'>3D view</a> of the map and the default-mode trajectory, coloured by its 3D error, with the ground "
           "truth, the loop closures and the 95 % radius (WebGL, opens from disk).</p>\n";
}

}  // namespace

ScenarioResult scenarioSection(const Scenario& s, const Published& published, Plotter& plots) {
    const json ep = readJson(s.dir + "/eval-paper/summary.json");
    const json ed = readJson(s.dir + "/eval-default/summary.json");
    ScenarioResult r;
    r.entry = scenarioEntry(s, ep, ed);
    r.html = intro(s, r.entry) + paperTable(s.name.substr(0, s.name.find('-')), ep, ed, published) +
             figures(s, plots);
    r.html += viewLink(s);
    if (s.simulated)
        r.html += "<div class='fig'><p>Mean skyplot along the route (Figure 3)</p>" +
                  stripSvgHeader(slurp(s.dir + "/skyplot/skyplot.svg")) + "</div>\n";
    return r;
}

}  // namespace ndtslam::report::detail
