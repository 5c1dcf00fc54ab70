#pragma once
// What the report's sections share: reading the study's files, HTML text, gnuplot figures.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ndtslam/report/report.hpp"

namespace ndtslam::report::detail {

using json = nlohmann::ordered_json;

std::string slurp(const std::string& path);    // Error naming a missing file
json parseJsonFile(const std::string& path);   // any JSON; Error naming a missing or broken file
json readJson(const std::string& path);        // a JSON object, else the same Error
std::string esc(const std::string& s);         // HTML text
std::string num(const json& v, int prec = 3);  // "n/a" for a non-number
std::string num(double v, int prec = 3);       // "n/a" for NaN

// The paper's published rows: experiment -> statistic ("mean", "std") -> column -> value.
using Published = std::map<std::string, std::map<std::string, std::map<std::string, double>>>;
Published readPublished(const std::string& path);
// published[exp]["mean"][column], NaN when the paper has none.
double publishedMean(const Published& p, const std::string& exp, const std::string& column);

// The <svg> element of an SVG file, for inlining ("" when there is none).
std::string stripSvgHeader(const std::string& s);

// gnuplot figures as inline SVG, written through a scratch folder.
class Plotter {
  public:
    Plotter(std::string scratch, std::vector<std::string>& warnings);
    bool enabled() const { return enabled_; }
    // The <svg> of `script` (after the common terminal settings), "" on failure (warned).
    std::string plot(const std::string& name, const std::string& script);
    // A titled figure block with the plot.
    std::string figure(const std::string& title, const std::string& name,
                       const std::string& script);
    const std::string& scratch() const { return scratch_; }
    // The whole SVG file a plot wrote ("" when it was not drawn).
    std::string file(const std::string& name) const;

  private:
    std::string scratch_;
    std::vector<std::string>& warnings_;
    bool enabled_ = false;
};

// The sections of the page, each returning its HTML and filling its part of the summary.
struct ScenarioResult {
    json entry;  // name, urbanization, traffic, both modes' eval summaries, ms per scan
    std::string html;
};
ScenarioResult scenarioSection(const Scenario& s, const Published& published, Plotter& plots);
std::string crossSection(const json& scenarios, const Published& published, Plotter& plots);
json findings(const json& scenarios);
std::string findingsTable(const json& findings);
std::string versusSection(const json& entries, const Published& published, json& rows);
std::string calibrationSection(const std::vector<CalibrationFit>& fits,
                               const std::vector<Scenario>& scenarios, json& summary);
// The simulator against real scans, from the demo's realism.json ("" when there is none);
// summary["realism"] gets its rows. realismMarkdown renders that summary part for study.md.
std::string realismSection(const std::string& realism_json, json& summary);
std::string realismMarkdown(const json& realism);
// study.md: the findings, paper mode vs default mode, each drive's table and the calibration
// study, from the summary.
std::string studyMarkdown(const json& summary, const Published& published);

// The three urbanization levels, each with its normal- and dense-traffic scenario.
struct Level {
    const char* label;
    const char* normal;
    const char* dense;
    const char* pub_normal;
    const char* pub_dense;
};
const std::vector<Level>& levels();
// The metrics of the paper's Tables 2-7 as the report shows them, each with where ours and the
// published value are found.
struct PaperRow {
    const char* label;
    std::string pub_key;   // column of published_tables.csv ("" = not published)
    std::string key, sub;  // eval summary.json field; its std is `sub` "std" or key + "_std"
    int prec;
};
const std::vector<PaperRow>& paperRows();
// Our value of a row in an eval summary, or its std (NaN when missing).
double oursValue(const json& eval, const PaperRow& r, bool sd);
// The published value of a row for an experiment, `stat` "mean" or "std" (NaN when none).
double publishedValue(const Published& p, const std::string& exp, const PaperRow& r, const char* stat);
// "mean <sep> std" as the paper's tables give them (the std where there is one), "n/a" for no
// mean.
std::string meanStdText(double mean, double sd, int prec, const std::string& sep);

// A paper-mode number of a scenario in the summary's list (NaN when missing).
double paperModeNumber(const json& scenarios, const std::string& name, const std::string& key,
                       const std::string& sub = "");

}  // namespace ndtslam::report::detail
