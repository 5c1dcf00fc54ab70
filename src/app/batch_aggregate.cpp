// The fleet's tables: batch.json and batch.md from the finished drives.
#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "batch.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/report/report.hpp"
#include "steps.hpp"

namespace ndtslam::app {

using json = nlohmann::ordered_json;

namespace {

json readJsonFile(const std::string& p) {
    try {
        return json::parse(readText(p));
    } catch (const std::exception&) {
        return json();
    }
}

// The paper's table columns (means over the epochs of each drive, as its Tables 2-7).
struct Column {
    const char* title;
    const char* key;
    const char* sub;
    std::string name() const { return std::string(key) + (sub[0] ? std::string("_") + sub : ""); }
};
const std::vector<Column>& columns() {
    static const std::vector<Column> c = {
        {"lateral m", "lateral", "mean"},       {"longitudinal m", "longitudinal", "mean"},
        {"altitude m", "altitude", "mean"},     {"2D paper m", "paper_2d", "mean"},
        {"3D paper m", "paper_3d", "mean"},     {"3D gradient paper m/s", "paper_gradient_3d", ""},
        {"3D Euclidean m", "error_3d", "mean"}, {"reliability m", "reliability", "mean"},
        {"coverage C_p√U", "coverage", ""},     {"coverage 95 % radius", "coverage_95", ""},
        {"ATE RMSE m", "ate_rmse_m", ""},       {"KITTI drift %", "kitti_t_err_pct", ""},
    };
    return c;
}

std::string fmt(double v, int prec = 2) {
    if (!std::isfinite(v)) return "–";
    std::ostringstream s;
    s << std::fixed << std::setprecision(prec) << v;
    return s.str();
}

int precision(const std::string& key) { return key.find("gradient") != std::string::npos ? 3 : 2; }

// One drive's row: its status, and for a finished one its run, skyplot and eval numbers.
json driveRow(const Entry& e, const std::string& out, json& failures) {
    const std::string dir = out + "/" + e.name;
    const json st = readJsonFile(dir + "/entry.json");
    json row = {{"name", e.name}, {"index", e.index}};
    row["status"] = st.is_object() && st.contains("status") ? st["status"] : json("not run");
    if (st.is_object() && st["status"] == "failed") {
        for (const char* k : {"exit_code", "error", "failed_step"}) row[k] = st[k];
        failures.push_back({{"name", e.name},
                            {"index", e.index},
                            {"step", st["failed_step"]},
                            {"exit_code", st["exit_code"]},
                            {"error", st["error"]}});
    }
    if (row["status"] != "ok" && row["status"] != "skipped") return row;
    const json run = readJsonFile(dir + "/run/run.json");
    const json ev = readJsonFile(dir + "/eval/summary.json");
    const json sky = readJsonFile(dir + "/skyplot/summary.json");
    if (run.is_object()) {
        row["scans"] = run["scans"];
        row["scans_per_s"] = run["scans_per_s"];
        if (run.contains("traffic_class")) {
            row["traffic_class"] = run["traffic_class"];
            row["traffic_mean_vehicles"] = run["traffic_mean_vehicles"];
        }
    }
    if (sky.is_object()) {
        row["urbanization_deg"] = sky["urbanization_deg"];
        row["urbanization_class"] = sky["class"];
    }
    if (ev.is_object())
        for (const auto& c : columns()) {
            const double v = report::jsonNumber(ev, c.key, c.sub);
            row["metrics"][c.name()] = std::isfinite(v) ? json(v) : json();
        }
    return row;
}

std::string tableHead(const std::string& manifest) {
    std::string h = "# ndtslam batch: " + manifest +
                    "\n\nPer drive, means over its epochs (the paper's Tables 2-7 layout; errors "
                    "in ENU against the "
                    "ground truth).\n\n| drive | status | urbanization | traffic |";
    for (const auto& c : columns()) h += std::string(" ") + c.title + " |";
    h += "\n|---|---|---|---|";
    for (std::size_t k = 0; k < columns().size(); ++k) h += "---:|";
    return h + "\n";
}

std::string tableRow(const json& row) {
    auto s = [&](const char* k) {
        return row.contains(k) && row[k].is_string() ? row[k].get<std::string>() : std::string("–");
    };
    std::string h =
        "| " + row["name"].get<std::string>() + " | " + row["status"].get<std::string>() + " | " +
        (row.contains("urbanization_deg")
             ? fmt(row["urbanization_deg"].get<double>(), 1) + "° " + s("urbanization_class")
             : "–") +
        " | " + s("traffic_class") + " |";
    for (const auto& c : columns()) {
        const std::string key = c.name();
        const bool has = row.contains("metrics") && row["metrics"].contains(key) &&
                         row["metrics"][key].is_number();
        h += " " + fmt(has ? row["metrics"][key].get<double>() : NAN, precision(c.key)) + " |";
    }
    return h + "\n";
}

// Figures 14-15 across the fleet: means of the drives' means by class (`field` of the row).
std::string classMeans(const std::vector<json>& rows, const char* field, const char* title,
                       json& dst) {
    std::map<std::string, std::vector<const json*>> groups;
    for (const json& row : rows)
        if (row.contains("metrics") && row.contains(field))
            groups[row[field].get<std::string>()].push_back(&row);
    std::string h = std::string("\n## Means by ") + title + "\n\n| " + title +
                    " | drives | lateral m | longitudinal m | altitude m | 3D paper m | 3D "
                    "gradient paper m/s | 3D "
                    "Euclidean m |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
    dst = json::object();
    for (const auto& [cls, members] : groups) {
        json m = {{"drives", members.size()}};
        h += "| " + cls + " | " + std::to_string(members.size()) + " |";
        for (const char* key : {"lateral_mean", "longitudinal_mean", "altitude_mean",
                                "paper_3d_mean", "paper_gradient_3d", "error_3d_mean"}) {
            double s = 0.0;
            int n = 0;
            for (const json* r : members) {
                const json& rm = (*r)["metrics"];
                if (rm.contains(key) && rm[key].is_number()) s += rm[key].get<double>(), ++n;
            }
            m[key] = n ? json(s / n) : json();
            h += " " + fmt(n ? s / n : NAN, precision(key)) + " |";
        }
        h += "\n";
        dst[cls] = m;
    }
    if (groups.empty()) h += "| (no drive with this class) | | | | | | | |\n";
    return h;
}

std::string failureList(const json& failures) {
    std::string h = "\n## Failures\n\n";
    if (failures.empty()) h += "None.\n";
    for (const auto& f : failures)
        h += "- " + f["name"].get<std::string>() + " (#" + std::to_string(f["index"].get<int>()) +
             "), " + f["step"].get<std::string>() + ", exit " +
             std::to_string(f["exit_code"].get<int>()) + ": " + f["error"].get<std::string>() +
             "\n";
    return h;
}

}  // namespace

json aggregate(const std::vector<Entry>& entries, const std::string& out,
               const std::string& manifest) {
    json all = json::array(), failures = json::array(), by_u, by_t;
    std::vector<json> rows;
    std::string md = tableHead(manifest);
    for (const Entry& e : entries) {
        rows.push_back(driveRow(e, out, failures));
        md += tableRow(rows.back());
        all.push_back(rows.back());
    }
    md += classMeans(rows, "urbanization_class", "urbanization", by_u);
    md += classMeans(rows, "traffic_class", "traffic", by_t);
    md += failureList(failures);
    json j = {{"manifest", manifest},    {"drives", all.size()}, {"entries", all},
              {"by_urbanization", by_u}, {"by_traffic", by_t},   {"failures", failures}};
    io::writeFilesAtomically(out, {{"batch.json", j.dump(2) + "\n"}, {"batch.md", md}});
    return j;
}

}  // namespace ndtslam::app
