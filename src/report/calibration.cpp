// The calibration study: each fit's held-out coverage per scenario, the paper's C_p sqrt(U)
// beside default mode's 95 % radius (as shipped, and refitted on the fit seeds).
#include <map>

#include "common.hpp"

namespace ndtslam::report::detail {

namespace {

const char* const kModels[] = {"cp_sqrt_u_1", "cp_sqrt_u_fitted", "cp_sqrt_u_refit", "run_radius95",
                               "drift"};

std::string head(const CalibrationFit& first) {
    // The shipped radius as the study's runs applied it.
    const json shipped = readJson(first.run_json).value("config", json::object());
    return "<h2 id='calibration'>Calibrated uncertainty on held-out drives</h2>\n<p>More drives of "
           "each scenario in "
           "default mode (other seeds than above, " +
           num(first.drive_s, 0) +
           " s each). <code>ndtslam calibrate</code> "
           "fits the bounds on the drives of some seeds and checks them on the others, then the "
           "other way round, so "
           "every drive is held out once. Each cell: the share of held-out epochs whose Euclidean "
           "3D error the bound "
           "covers (the target is 90-97 %), and in brackets the bound's mean over the error's mean "
           "(above 1 it "
           "over-estimates, below 1 it under-estimates). The bounds: the paper's reliability "
           "C<sub>p</sub>&radic;U "
           "(eq 4-10) with the paper's C<sub>p</sub> = 1, with C<sub>p</sub> fitted, and with "
           "C<sub>t</sub>, "
           "C<sub>N</sub> (eq 5-6: the pair that gives the sharpest bound at 95 % on the fit "
           "seeds) and then "
           "C<sub>p</sub> fitted; default mode's 95 % radius as shipped (" +
           num(shipped.value("radius95_per_m", json()), 5) + " &times; distance &times; exp(" +
           num(shipped.value("radius95_moving_gain", json()), 3) +
           " &times; mean moving vehicles per scan), fitted on 72 drives of seeds 1-12, so held "
           "out here as well); "
           "and the same drift model refitted on the fit seeds. A drive's error is a drift, so "
           "within one drive the "
           "epochs are not independent: coverage means something over many drives, not on one long "
           "drive (the table "
           "above).</p>\n<table><tr><th>scenario</th><th>fitted on seeds &rarr; held "
           "out</th><th>epochs</th>"
           "<th>C<sub>p</sub>&radic;U, C<sub>p</sub> = 1 (paper)</th><th>C<sub>p</sub>&radic;U, "
           "C<sub>p</sub> "
           "fitted</th><th>C<sub>p</sub>&radic;U, C<sub>t</sub> C<sub>N</sub> C<sub>p</sub> "
           "fitted</th><th>95 % "
           "radius, shipped</th><th>95 % radius, refitted</th></tr>\n";
}

std::string cell(const json& row, const char* m) {
    const json& c = row["coverage"][m];
    const json& b = row["bound_over_error"][m];
    return c.is_number() ? num(100.0 * c.get<double>(), 1) + " % (" + num(b, 2) + ")"
                         : std::string("n/a");
}

struct Tally {
    std::map<std::string, int> in_band;
    int rows = 0;
};

// The held-out rows of one fit, per scenario; returns the fit's summary entry.
json fitRows(const CalibrationFit& f, const std::vector<Scenario>& scenarios, Tally& tally,
             std::string& h) {
    const json j = readJson(f.json);
    json groups = json::array(), pooled;
    for (const json& row : j.value("rows", json::array())) {
        if (row["set"] != "held out, pooled") continue;
        const std::string name = row["name"].get<std::string>();
        if (name.rfind("group ", 0) != 0) {
            pooled = row;
            continue;
        }
        std::string label = name.substr(6);
        for (const Scenario& sc : scenarios)
            if (sc.name.rfind(label + "-", 0) == 0) label = sc.name;
        h += "<tr><td>" + esc(label) + "</td><td>" + esc(f.fit_seeds) + " &rarr; " +
             esc(f.held_seeds) + "</td><td>" + row["epochs"].dump() + "</td>";
        for (const char* m : kModels) {
            h += "<td>" + cell(row, m) + "</td>";
            const json& c = row["coverage"][m];
            tally.in_band[m] += c.is_number() && c.get<double>() >= 0.90 && c.get<double>() <= 0.97;
        }
        h += "</tr>\n";
        ++tally.rows;
        groups.push_back({{"scenario", label},
                          {"epochs", row["epochs"]},
                          {"coverage", row["coverage"]},
                          {"bound_over_error", row["bound_over_error"]}});
    }
    return {{"fit_seeds", f.fit_seeds}, {"held_out_seeds", f.held_seeds},
            {"model", j["model"]},      {"paper_refit", j["paper_refit"]},
            {"held_out", groups},       {"held_out_pooled", pooled}};
}

std::string fittedText(const json& splits) {
    std::string h = "<p>Fitted: ";
    for (const json& sp : splits) {
        const json& m = sp["model"];
        const json& pr = sp["paper_refit"];
        h += "on seeds " + esc(sp["fit_seeds"].get<std::string>()) + ", C<sub>p</sub> " +
             num(m["C_p"], 3) + " (with C<sub>t</sub> " + num(pr["C_t"], 3) +
             " and C<sub>N</sub> " + num(pr["C_N"], 4) + ": " + num(pr["C_p"], 3) +
             "; C<sub>r</sub> " + num(pr["C_r"], 5) +
             " rad, from each step's rotation error), radius per metre " +
             num(m["radius95_per_m"], 5) + ", traffic gain " + num(m["radius95_moving_gain"], 3) +
             "; ";
    }
    return h +
           "the models are in <code>calibration/fit-seeds-*/model.yaml</code> (<code>ndtslam run "
           "--config</code> takes them).</p>\n";
}

}  // namespace

std::string calibrationSection(const std::vector<CalibrationFit>& fits,
                               const std::vector<Scenario>& scenarios, json& summary) {
    if (fits.empty()) return "";
    std::string h = head(fits[0]);
    Tally tally;
    json splits = json::array();
    for (const CalibrationFit& f : fits) splits.push_back(fitRows(f, scenarios, tally, h));
    h += "<tr><th colspan='3'>held-out scenario rows within 90-97 %</th>";
    json band;
    for (const char* m : kModels) {
        h += "<th>" + std::to_string(tally.in_band[m]) + " of " + std::to_string(tally.rows) +
             "</th>";
        band[m] = tally.in_band[m];
    }
    band["of"] = tally.rows;
    h += "</tr>\n</table>\n" + fittedText(splits);
    summary["calibration"] = {
        {"drive_s", fits[0].drive_s}, {"splits", splits}, {"held_out_rows_in_band", band}};
    return h;
}

}  // namespace ndtslam::report::detail
