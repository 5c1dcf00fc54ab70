// Paper mode against default mode, drive by drive, beside the paper's numbers.
#include <cmath>

#include "common.hpp"

namespace ndtslam::report::detail {

namespace {

const char* kVersusHead =
    "<h2 id='paper-vs-default'>Paper mode vs default mode</h2>\n<p>The same drives through the "
    "paper's pipeline and "
    "through ndtslam's default pipeline. 3D errors in the paper's convention (lateral + "
    "longitudinal + altitude, "
    "means over the drive) for both modes, the Euclidean 3D error of default mode, how often a "
    "bound covers the "
    "Euclidean 3D error (the paper's C<sub>p</sub>&radic;U in both modes and default mode's 95 % "
    "radius on the same "
    "drive, side by side; the target is 90-97 %) with the bound's mean over the error's mean in "
    "brackets (above 1: "
    "it over-estimates, below 1: it under-estimates), and the run time per "
    "scan.</p>\n<table><tr><th>drive</th>"
    "<th>published 3D (paper)</th><th>paper mode 3D</th><th>default mode 3D</th><th>paper / "
    "default</th><th>default "
    "mode Euclidean 3D</th><th>paper mode: C<sub>p</sub>&radic;U coverage</th><th>default mode: "
    "C<sub>p</sub>&radic;U "
    "coverage</th><th>default mode: 95 % radius coverage</th><th>ms/scan paper / "
    "default</th></tr>\n";

// Mean bound over mean Euclidean 3D error: > 1 over-estimates, < 1 under-estimates.
double boundOverError(const json& eval, const char* bound) {
    const double b = jsonNumber(eval, bound, "mean"), err = jsonNumber(eval, "error_3d", "mean");
    return err > 0.0 ? b / err : NAN;
}

std::string pct(double v) { return std::isnan(v) ? std::string("n/a") : num(100.0 * v, 0) + " %"; }

json versusRow(const json& e, const Published& published) {
    const std::string name = e["name"].get<std::string>();
    const json &pm = e["paper_mode"], &dm = e["default_mode"];
    const double p3 = jsonNumber(pm, "paper_3d", "mean"), d3 = jsonNumber(dm, "paper_3d", "mean");
    json row = {{"name", name},
                {"published_paper_3d_m",
                 publishedMean(published, name.substr(0, name.find('-')), "paper_3d_m")},
                {"paper_mode_paper_3d_m", p3},
                {"default_mode_paper_3d_m", d3},
                {"paper_over_default", d3 > 0.0 ? p3 / d3 : NAN},
                {"default_mode_error_3d_m", jsonNumber(dm, "error_3d", "mean")},
                {"coverage_paper_mode", jsonNumber(pm, "coverage")},
                {"coverage_default_mode", jsonNumber(dm, "coverage_95")},
                {"coverage_default_mode_cp_sqrt_u", jsonNumber(dm, "coverage")},
                {"bound_over_error_paper_mode", boundOverError(pm, "reliability")},
                {"bound_over_error_default_mode_cp_sqrt_u", boundOverError(dm, "reliability")},
                {"bound_over_error_default_mode", boundOverError(dm, "radius95")},
                {"ms_per_scan_paper", jsonNumber(e["ms_per_scan"], "paper")},
                {"ms_per_scan_default", jsonNumber(e["ms_per_scan"], "default")}};
    for (auto& [k, v] : row.items())
        if (v.is_number_float() && std::isnan(v.get<double>())) v = nullptr;
    return row;
}

std::string versusHtml(const json& r) {
    auto val = [&](const char* k, int prec) { return num(r[k], prec); };
    const std::string ratio =
        r["paper_over_default"].is_number() ? num(r["paper_over_default"], 1) + "&times;" : "n/a";
    auto cover = [&](const char* c, const char* b) {
        return (r[c].is_number() ? pct(r[c].get<double>()) : "n/a") + " (" + num(r[b], 2) + ")";
    };
    return "<tr><td>" + esc(r["name"].get<std::string>()) + "</td><td>" +
           val("published_paper_3d_m", 2) + "</td><td>" + val("paper_mode_paper_3d_m", 2) +
           "</td><td>" + val("default_mode_paper_3d_m", 2) + "</td><td>" + ratio + "</td><td>" +
           val("default_mode_error_3d_m", 2) + "</td><td>" +
           cover("coverage_paper_mode", "bound_over_error_paper_mode") + "</td><td>" +
           cover("coverage_default_mode_cp_sqrt_u", "bound_over_error_default_mode_cp_sqrt_u") +
           "</td><td>" + cover("coverage_default_mode", "bound_over_error_default_mode") +
           "</td><td>" + val("ms_per_scan_paper", 1) + " / " + val("ms_per_scan_default", 1) +
           "</td></tr>\n";
}

}  // namespace

std::string versusSection(const json& entries, const Published& published, json& rows) {
    rows = json::array();
    std::string h = kVersusHead;
    for (const json& e : entries) {
        rows.push_back(versusRow(e, published));
        h += versusHtml(rows.back());
    }
    return h + "</table>\n";
}

}  // namespace ndtslam::report::detail
