// The report module on a study laid out by hand: the paper's table cells, the four findings and
// the paper-vs-default rows follow from the numbers written here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ndtslam/core/error.hpp"
#include "ndtslam/report/report.hpp"
#include "test_util.hpp"

using namespace ndtslam;
using namespace ndtslam::test;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

struct Numbers {
    double paper_3d, gradient, altitude, lateral, coverage;
};

json evalSummary(const Numbers& n) {
    auto stat = [](double mean, double sd) { return json{{"mean", mean}, {"std", sd}}; };
    return {{"epochs", 100},
            {"duration_s", 20.0},
            {"lateral", stat(n.lateral, 0.5)},
            {"longitudinal", stat(1.0, 0.25)},
            {"altitude", stat(n.altitude, 0.1)},
            {"paper_3d", stat(n.paper_3d, 1.0)},
            {"error_3d", stat(n.paper_3d / 2.0, 0.5)},
            {"reliability", stat(2.0, 0.2)},
            {"radius95", stat(1.0, 0.1)},
            {"paper_gradient_3d", n.gradient},
            {"paper_gradient_3d_std", n.gradient / 4.0},
            {"coverage", n.coverage},
            {"coverage_95", 0.9}};
}

void writeJson(const std::string& path, const json& j) {
    fs::create_directories(fs::path(path).parent_path());
    writeFile(path, j.dump());
}

// A drive's folder: both modes' runs (8 and 4 ms a scan) and evals, and for a simulated one
// the scenario and its skyplot.
void layDrive(const std::string& dir, bool simulated, const Numbers& paper, const Numbers& def) {
    writeJson(dir + "/eval-paper/summary.json", evalSummary(paper));
    writeJson(dir + "/eval-default/summary.json", evalSummary(def));
    writeJson(dir + "/run-paper/run.json", {{"scans_per_s", 125.0}});
    writeJson(dir + "/run-default/run.json",
              {{"scans_per_s", 250.0}, {"traffic_mean_vehicles", 3.5}});
    if (!simulated) return;
    const bool dense = dir.size() > 6 && dir.compare(dir.size() - 6, 6, "-dense") == 0;
    writeJson(
        dir + "/sim/scenario.json",
        {{"traffic", dense ? "dense" : "normal"}, {"mean_vehicles", 4.0}, {"duration_s", 20.0}});
    writeJson(dir + "/skyplot/summary.json", {{"urbanization_deg", 20.0}, {"class", "sparse"}});
    writeFile(dir + "/skyplot/skyplot.svg", "<?xml version='1.0'?>\n<svg id='sky'></svg>\n");
}

// Paper mode's numbers per scenario that bear out all four findings: the error grows with
// traffic, dense urban's gradient is over twice the others', altitude dominates there, and
// C_p sqrt(U) covers most epochs in normal traffic and few in dense.
std::map<std::string, Numbers> findingsHold() {
    return {{"exp1-sparse-normal", {4.0, 0.02, 1.0, 2.0, 0.8}},
            {"exp2-sparse-dense", {6.0, 0.03, 1.0, 2.0, 0.3}},
            {"exp3-dense-normal", {8.0, 0.10, 5.0, 2.0, 0.7}},
            {"exp4-dense-dense", {9.0, 0.12, 6.0, 2.0, 0.2}},
            {"exp5-suburban-normal", {3.0, 0.02, 1.0, 2.0, 0.9}},
            {"exp6-suburban-dense", {5.0, 0.03, 1.0, 2.0, 0.4}}};
}

json writeStudy(const TempDir& d, const std::map<std::string, Numbers>& paper,
                std::vector<std::string>& warnings) {
    report::Study study;
    study.published = dataPath("paper/published_tables.csv");
    for (const auto& [name, n] : paper) {
        layDrive(d.file(name), true, n, {3.0, 0.01, 0.5, 0.5, 0.5});
        study.scenarios.push_back({name, d.file(name), true});
    }
    layDrive(d.file("kitti00"), false, {2.0, 0.05, 0.5, 1.0, 0.5}, {1.0, 0.02, 0.2, 0.3, 0.5});
    study.scenarios.push_back({"kitti00", d.file("kitti00"), false});
    return report::writeReport(d.file("out"), study, warnings);
}

}  // namespace

TEST(Report, TablesFindingsAndRowsFollowFromTheInputs) {
    TempDir d;
    std::vector<std::string> warnings;
    const json s = writeStudy(d, findingsHold(), warnings);
    ASSERT_EQ(s["scenarios"].size(), 6u);
    EXPECT_EQ(s["real_sequence"]["name"], "kitti00");
    for (const json& f : s["findings"]) EXPECT_EQ(f["reproduced"], true) << f["finding"];
    // exp1: paper mode 4.0 m against default 3.0 m; 8 and 4 ms a scan.
    const json& row = s["paper_vs_default"][0];
    EXPECT_EQ(row["name"], "exp1-sparse-normal");
    EXPECT_DOUBLE_EQ(row["paper_over_default"].get<double>(), 4.0 / 3.0);
    EXPECT_DOUBLE_EQ(row["published_paper_3d_m"].get<double>(), 9.69);  // Table 2
    EXPECT_DOUBLE_EQ(row["ms_per_scan_paper"].get<double>(), 8.0);
    EXPECT_DOUBLE_EQ(row["bound_over_error_default_mode"].get<double>(), 1.0 / 1.5);
    EXPECT_TRUE(
        s["paper_vs_default"][6]["published_paper_3d_m"].is_null());  // KITTI: not in the paper
    const std::string html = readFile(d.file("out/report.html"));
    // The paper's layout: mean and std, published (Table 2: lateral 3.44, std 1.88) beside ours.
    EXPECT_NE(
        html.find("<td>Lateral (m)</td><td>3.44 &plusmn; 1.88</td><td>2.00 &plusmn; 0.50</td>"),
        std::string::npos);
    EXPECT_NE(html.find("<td>3D gradient, paper (m/s)</td><td>0.024 &plusmn; 0.010</td><td>0.020 "
                        "&plusmn; 0.005</td>"),
              std::string::npos);
    EXPECT_NE(html.find("<svg id='sky'></svg>"), std::string::npos);  // the skyplot inlined
    // study.md: the same tables in Markdown (Table 2's published row beside ours).
    const std::string md = readFile(d.file("out/study.md"));
    EXPECT_NE(md.find("| The mean 3D error grows with traffic at every urbanization level | yes |"), std::string::npos);
    EXPECT_NE(md.find("| published (paper) | 3.44 ± 1.88 | 3.19 ± 1.79 | 3.05 ± 1.02 | 6.64 ± 3.29 | 9.69 ± 4.12 | "
                      "0.024 ± 0.010 |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| ours, paper mode | 2.00 ± 0.50 | 1.00 ± 0.25 | 1.00 ± 0.10 | n/a | 4.00 ± 1.00 | 0.020 ± 0.005 |"),
              std::string::npos)
        << md;
    EXPECT_NE(md.find("| exp1-sparse-normal | 9.69 | 4.00 | 3.00 | 1.50 |"), std::string::npos) << md;
}

TEST(Report, AFindingTheNumbersContradictIsNotReproduced) {
    TempDir d;
    std::map<std::string, Numbers> paper = findingsHold();
    paper["exp4-dense-dense"].altitude = 1.0;  // below lateral (2.0): altitude no longer dominates
    paper["exp6-suburban-dense"].paper_3d = 2.0;  // below exp5's 3.0: no growth with traffic there
    std::vector<std::string> warnings;
    const json s = writeStudy(d, paper, warnings);
    EXPECT_EQ(s["findings"][0]["reproduced"], false);
    EXPECT_EQ(s["findings"][1]["reproduced"], true);
    EXPECT_EQ(s["findings"][2]["reproduced"], false);
    EXPECT_EQ(s["findings"][3]["reproduced"], true);
}

TEST(Report, AMissingStepIsAnErrorNamingItsFile) {
    TempDir d;
    std::vector<std::string> warnings;
    report::Study study;
    study.published = dataPath("paper/published_tables.csv");
    study.scenarios.push_back({"kitti00", d.file("kitti00"), false});
    try {
        report::writeReport(d.file("out"), study, warnings);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("eval-paper/summary.json"), std::string::npos)
            << e.what();
    }
    EXPECT_FALSE(fs::exists(d.file("out")));  // nothing written
}

// The realism table: each row's medians, tolerance and verdict as realism.json has them, the
// count of rows within (rows without a tolerance not counted), on the page and in study.md.
TEST(Report, TheRealismTableShowsEachStatisticAndTheCountWithin) {
    TempDir d;
    const std::string rows = R"j([
  {"statistic": "cells scattered", "real": {"median": 0.39}, "simulated": {"median": 0.35},
   "tolerance": "±0.1", "within": true},
  {"statistic": "NDT step error m, from zero motion", "real": {"median": 0.019},
   "simulated": {"median": 0.004}, "tolerance": "×2 (median, p90)", "within": false},
  {"statistic": "step length m", "real": {"median": 0.95}, "simulated": {"median": 0.69},
   "tolerance": "", "within": true}])j";
    writeFile(d.file("realism.json"), rows);
    std::vector<std::string> warnings;
    report::Study study;
    study.published = dataPath("paper/published_tables.csv");
    layDrive(d.file("kitti00"), false, {2.0, 0.05, 0.5, 1.0, 0.5}, {1.0, 0.02, 0.2, 0.3, 0.5});
    study.scenarios.push_back({"kitti00", d.file("kitti00"), false});
    study.realism = d.file("realism.json");
    const json s = report::writeReport(d.file("out"), study, warnings);
    EXPECT_EQ(s["realism"]["within"], 1);
    EXPECT_EQ(s["realism"]["checked"], 2);
    const std::string html = readFile(d.file("out/report.html"));
    EXPECT_NE(html.find("<tr><td>cells scattered</td><td>0.39</td><td>0.35</td><td>±0.1</td><td>yes</td></tr>"),
              std::string::npos);
    EXPECT_NE(html.find("1 of 2 statistics within their tolerance"), std::string::npos);
    const std::string md = readFile(d.file("out/study.md"));
    EXPECT_NE(md.find("| NDT step error m, from zero motion | 0.019 | 0.004 | ×2 (median, p90) | no |"),
              std::string::npos)
        << md;
    writeFile(d.file("realism.json"), "{\"not\": \"rows\"}");
    EXPECT_THROW(report::writeReport(d.file("out2"), study, warnings), Error);
}
