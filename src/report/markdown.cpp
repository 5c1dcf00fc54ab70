// study.md: the study's tables as Markdown, from the summary the report writes (docs/study.md
// is this file from a full `ndtslam demo`).
#include <cmath>

#include "common.hpp"

namespace ndtslam::report::detail {

namespace {

std::string cell(const json& v, int prec) { return v.is_number() ? num(v, prec) : "n/a"; }

std::string pct(const json& v) {
    return v.is_number() ? num(100.0 * v.get<double>(), 0) + " %" : "n/a";
}

// The rows of the paper's tables that study.md shows, in its column order.
std::vector<const PaperRow*> studyRows() {
    std::vector<const PaperRow*> rows;
    for (const char* key : {"lateral", "longitudinal", "altitude", "paper_2d", "paper_3d", "paper_gradient_3d"})
        for (const PaperRow& r : paperRows())
            if (r.key == key) rows.push_back(&r);
    return rows;
}

std::string findingsSection(const json& findings) {
    std::string h = R"(## The paper's findings, checked

Each conclusion of the paper's section 5 against these paper-mode runs.

| finding | reproduced | evidence |
|---|---|---|
)";
    for (const json& f : findings)
        h += "| " + f["finding"].get<std::string>() + " | " +
             (f["reproduced"].is_null()     ? "not checked"
              : f["reproduced"].get<bool>() ? "yes"
                                            : "no") +
             " | " + f["evidence"].get<std::string>() + " |\n";
    return h;
}

std::string versusSection(const json& rows) {
    std::string h = R"(
## Paper mode vs default mode

Mean 3D error in the paper's convention (lateral + longitudinal + altitude), how often each
bound covers the Euclidean 3D error (target 90-97 %), and the time per scan.

| drive | published 3D m | paper mode 3D m | default mode 3D m | default Euclidean 3D m | paper C_p√U coverage | default 95 % radius coverage | ms/scan paper / default |
|---|---:|---:|---:|---:|---:|---:|---:|
)";
    for (const json& r : rows)
        h += "| " + r["name"].get<std::string>() + " | " + cell(r["published_paper_3d_m"], 2) +
             " | " + cell(r["paper_mode_paper_3d_m"], 2) + " | " +
             cell(r["default_mode_paper_3d_m"], 2) + " | " + cell(r["default_mode_error_3d_m"], 2) +
             " | " + pct(r["coverage_paper_mode"]) + " | " + pct(r["coverage_default_mode"]) +
             " | " + cell(r["ms_per_scan_paper"], 1) + " / " + cell(r["ms_per_scan_default"], 1) +
             " |\n";
    return h;
}

// Tables 2-7's layout: rows the statistics' means ± std, per mode, beside the published.
std::string scenarioTable(const json& e, const Published& published) {
    const std::string name = e["name"].get<std::string>(), exp = name.substr(0, name.find('-'));
    std::string h = "\n### " + name + "\n\n";
    if (e.contains("urbanization_deg"))
        h += "Urbanization " + num(e["urbanization_deg"], 1) + "° (" +
             e["class"].get<std::string>() + "), traffic " + e["traffic_class"].get<std::string>() +
             ", " + num(e["duration_s"], 0) + " s.\n\n";
    const std::vector<const PaperRow*> rows = studyRows();
    h += "| | lateral m | longitudinal m | altitude m | 2D m | 3D m | 3D gradient m/s "
         "|\n|---|---:|---:|---:|---:|---:|---:|\n";
    if (published.count(exp)) {
        h += "| published (paper) |";
        for (const PaperRow* r : rows) {
            const double mean = publishedValue(published, exp, *r, "mean");
            h += " " + (std::isnan(mean) ? "" : meanStdText(mean, publishedValue(published, exp, *r, "std"), r->prec, " ± ")) +
                 " |";
        }
        h += "\n";
    }
    for (const auto& [label, mode] :
         {std::pair{"ours, paper mode", "paper_mode"}, {"ours, default mode", "default_mode"}}) {
        h += std::string("| ") + label + " |";
        for (const PaperRow* r : rows)
            h += " " + meanStdText(oursValue(e.at(mode), *r, false), oursValue(e.at(mode), *r, true), r->prec, " ± ") + " |";
        h += "\n";
    }
    return h;
}

std::string calibrationSection(const json& cal) {
    if (!cal.is_object()) return "";
    std::string h = R"(
## Calibrated uncertainty on held-out drives

The share of held-out epochs whose Euclidean 3D error each bound covers (target 90-97 %).

| scenario | fitted → held out | epochs | C_p√U, C_p = 1 | C_p√U, C_p fitted | C_p√U, C_t C_N C_p fitted | 95 % radius, shipped | 95 % radius, refitted |
|---|---|---:|---:|---:|---:|---:|---:|
)";
    for (const json& sp : cal["splits"])
        for (const json& g : sp["held_out"]) {
            h += "| " + g["scenario"].get<std::string>() + " | " +
                 sp["fit_seeds"].get<std::string>() + " → " +
                 sp["held_out_seeds"].get<std::string>() + " | " + g["epochs"].dump() + " |";
            for (const char* m :
                 {"cp_sqrt_u_1", "cp_sqrt_u_fitted", "cp_sqrt_u_refit", "run_radius95", "drift"})
                h += " " +
                     (g["coverage"][m].is_number()
                          ? num(100.0 * g["coverage"][m].get<double>(), 1) + " %"
                          : std::string("n/a")) +
                     " |";
            h += "\n";
        }
    return h;
}

}  // namespace

std::string studyMarkdown(const json& summary, const Published& published) {
    std::string h = R"(# The six-scenario study

Generated by `ndtslam demo`: `study.md` in its output folder, and this page is that file from a
full run (`ndtslam demo --out demo-out`). Paper mode is the paper's pipeline, default mode
ndtslam's; errors are after aligning the first pose, as the paper does.)";
    if (summary.value("quick", false)) h += "\n**Quick run:** 20 s a scenario, not comparable with the paper's drives.";
    h += "\n\n" + findingsSection(summary["findings"]) + versusSection(summary["paper_vs_default"]);
    h += "\n## Each drive (the paper's Tables 2-7: mean ± std)\n";
    for (const json& e : summary["scenarios"]) h += scenarioTable(e, published);
    if (summary["real_sequence"].is_object())
        h += scenarioTable(summary["real_sequence"], published);
    return h + calibrationSection(summary.value("calibration", json())) +
           realismMarkdown(summary.value("realism", json()));
}

}  // namespace ndtslam::report::detail
