// `ndtslam batch MANIFEST --out DIR`: many drives, each run + eval (+ skyplot), locally N at a
// time or as a Slurm job array, resumable, aggregated into the paper's tables across a fleet.
#include <sys/wait.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/report/report.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"
#include "steps.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

struct BatchOptions {
    std::string manifest, out, only, partition, time = "01:00:00";
    int jobs = 1, cpus_per_task = 1;
    bool aggregate = false, slurm = false, dry_run = false, quiet = false;
};

// One drive of the manifest, paths made absolute (relative ones are relative to the manifest).
struct Entry {
    int index = 0;
    std::string name, input, topic;
    long start = -1, count = -1;
    std::string gt, gt_format, gt_topic, gt_columns, gt_calib, gt_times, align;
    std::string buildings, ground_field, skyplot_trajectory, origin;
    std::string mode, config_yaml;  // config overrides as YAML text ("" = none)
    std::string canonical;          // the entry as given, for the hash
};

const std::set<std::string>& knownKeys() {
    static const std::set<std::string> k = {"name", "input", "topic", "start", "count", "gt", "gt_format",
                                            "gt_topic", "gt_columns", "gt_calib", "gt_times", "align",
                                            "buildings", "ground_field", "skyplot_trajectory", "origin",
                                            "mode", "config"};
    return k;
}

std::vector<Entry> readManifest(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw Error(path, "no such manifest file");
    YAML::Node root;
    try {
        root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
        throw Error(path, std::string("not valid YAML: ") + e.what());
    }
    if (!root.IsSequence() || root.size() == 0)
        throw Error(path, "expected a list of drives (one '- name: ... input: ...' entry each)");
    const fs::path base = fs::absolute(path).parent_path();
    auto abs = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string(); };
    std::vector<Entry> out;
    std::set<std::string> names;
    for (std::size_t i = 0; i < root.size(); ++i) {
        const YAML::Node n = root[i];
        std::string where = path + ": entry " + std::to_string(i);
        if (!n.IsMap()) throw Error(where, "expected a map with name and input");
        Entry e;
        e.index = int(i);
        auto str = [&](const char* key) -> std::string {
            if (!n[key]) return "";
            try {
                return n[key].as<std::string>();
            } catch (const YAML::Exception&) {
                throw Error(where, "field '" + std::string(key) + "': expected a text value");
            }
        };
        e.name = str("name");
        if (!e.name.empty()) where = path + ": entry '" + e.name + "' (#" + std::to_string(i) + ")";
        for (const auto& kv : n) {
            if (!kv.first.IsScalar()) throw Error(where, "field names must be plain names");
            const std::string key = kv.first.Scalar();
            if (!knownKeys().count(key)) throw Error(where, "unknown field '" + key + "'");
        }
        if (e.name.empty()) throw Error(where, "field 'name' is required");
        for (char c : e.name)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
                throw Error(where, "field 'name': only letters, digits, '-', '_' and '.' (it names a folder)");
        if (e.name == "." || e.name == ".." || e.name == "slurm") throw Error(where, "field 'name': '" + e.name + "' is reserved");
        if (!names.insert(e.name).second) throw Error(where, "field 'name': '" + e.name + "' appears twice");
        auto need_path = [&](const char* key, bool required) {
            const std::string v = str(key);
            if (v.empty()) {
                if (required) throw Error(where, "field '" + std::string(key) + "' is required");
                return std::string();
            }
            const std::string a = abs(v);
            if (!fs::exists(a, ec)) throw Error(where, "field '" + std::string(key) + "': no such file or folder '" + a + "'");
            return a;
        };
        e.input = need_path("input", true);
        e.topic = str("topic");
        auto integer = [&](const char* key) -> long {
            if (!n[key]) return -1;
            try {
                const long v = n[key].as<long>();
                if (v < 0) throw Error(where, "field '" + std::string(key) + "': must be >= 0");
                return v;
            } catch (const YAML::Exception&) {
                throw Error(where, "field '" + std::string(key) + "': expected a whole number");
            }
        };
        e.start = integer("start");
        e.count = integer("count");
        if (e.count == 0) throw Error(where, "field 'count': must be positive");
        e.gt = need_path("gt", false);
        e.gt_format = str("gt_format");
        if (!e.gt_format.empty() && e.gt_format != "tum" && e.gt_format != "kitti" && e.gt_format != "gnss-csv")
            throw Error(where, "field 'gt_format': expected tum, kitti or gnss-csv, got '" + e.gt_format + "'");
        if (e.gt.empty() && (!e.gt_format.empty() || n["gt_topic"] || n["gt_columns"]))
            throw Error(where, "gt_format / gt_topic / gt_columns need a 'gt'");
        e.gt_topic = str("gt_topic");
        e.gt_columns = str("gt_columns");
        e.gt_calib = need_path("gt_calib", false);
        e.gt_times = need_path("gt_times", false);
        e.align = str("align");
        if (!e.align.empty() && e.align != "initial" && e.align != "se3" && e.align != "none")
            throw Error(where, "field 'align': expected initial, se3 or none");
        e.buildings = need_path("buildings", false);
        e.ground_field = str("ground_field");
        e.skyplot_trajectory = need_path("skyplot_trajectory", false);
        if (n["origin"]) {
            std::vector<double> o;
            try {
                o = n["origin"].as<std::vector<double>>();
            } catch (const YAML::Exception&) {
                throw Error(where, "field 'origin': expected [lat, lon, h]");
            }
            if (o.size() != 3 || std::abs(o[0]) > 90.0 || std::abs(o[1]) > 180.0)
                throw Error(where, "field 'origin': expected [lat, lon, h] in degrees and metres");
            std::ostringstream s;
            s << std::setprecision(12) << o[0] << ',' << o[1] << ',' << o[2];
            e.origin = s.str();
        }
        if (!e.buildings.empty() && e.skyplot_trajectory.empty()) {
            if (!e.gt.empty() && (e.gt_format.empty() || e.gt_format == "tum")) {
                e.skyplot_trajectory = e.gt;  // the ground truth is in the ENU frame of `origin`
            } else {
                throw Error(where, "'buildings' needs a TUM trajectory in ENU for the skyplot: give "
                                   "'skyplot_trajectory' (or a TUM 'gt')");
            }
        }
        e.mode = str("mode");
        try {
            std::optional<odometry::Mode> mode;
            if (!e.mode.empty()) mode = odometry::modeFromString(e.mode);
            std::string text;
            if (n["config"]) {
                if (!n["config"].IsMap()) throw Error(where, "field 'config': expected a map of run settings");
                YAML::Emitter em;
                em << n["config"];
                e.config_yaml = std::string(em.c_str()) + "\n";
                text = e.config_yaml;
            }
            pipeline::validateConfig(pipeline::configFromYaml(text, "config", mode).config, "config");
        } catch (const Error& ex) {
            throw Error(where, ex.what());
        }
        YAML::Emitter em;
        em << n;
        e.canonical = em.c_str();
        out.push_back(e);
    }
    return out;
}

// FNV-1a: enough to tell inputs apart (not a security hash).
std::uint64_t fnv(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

// Identity of an input: each file's name, size and modification time (a folder's files and
// those of its velodyne/ subfolder).
std::string inputIdentity(const std::string& path) {
    std::error_code ec;
    std::ostringstream s;
    auto file = [&](const fs::path& p) {
        s << p.filename().string() << ' ' << fs::file_size(p, ec) << ' '
          << fs::last_write_time(p, ec).time_since_epoch().count() << '\n';
    };
    if (fs::is_directory(path, ec)) {
        std::vector<fs::path> files;
        for (const fs::path& d : {fs::path(path), fs::path(path) / "velodyne"})
            if (fs::is_directory(d, ec))
                for (const auto& e : fs::directory_iterator(d, ec))
                    if (e.is_regular_file()) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) file(f);
    } else {
        file(path);
    }
    return s.str();
}

std::string hexHash(const Entry& e, const std::string& build) {
    std::uint64_t h = fnv(e.canonical);
    for (const std::string* p : {&e.input, &e.gt, &e.buildings, &e.skyplot_trajectory})
        if (!p->empty()) h = fnv(*p + "\n" + inputIdentity(*p), h);
    h = fnv(build, h);
    char buf[17];
    std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::vector<Step> entrySteps(const Entry& e, const std::string& dir, const std::string& hash) {
    std::vector<Step> steps;
    std::vector<std::string> run = {"run",     e.input,  "--out", dir + "/run", "--traffic",
                                    "--quiet", "--meta", "batch_hash=" + hash};
    auto add = [](std::vector<std::string>& a, const char* flag, const std::string& value) {
        if (!value.empty()) a.insert(a.end(), {flag, value});
    };
    add(run, "--topic", e.topic);
    if (e.start >= 0) add(run, "--start", std::to_string(e.start));
    if (e.count >= 0) add(run, "--count", std::to_string(e.count));
    add(run, "--mode", e.mode);
    if (!e.config_yaml.empty()) add(run, "--config", dir + "/config.yaml");
    steps.push_back({e.name + ": run", run, dir + "/run", "run.json", hash});
    if (!e.gt.empty()) {
        std::vector<std::string> ev = {"eval",          "--estimate", dir + "/run/trajectory.tum",      "--gt", e.gt,
                                       "--reliability", dir + "/run/reliability.csv", "--quiet", "--out", dir + "/eval"};
        add(ev, "--gt-format", e.gt_format);
        add(ev, "--gt-topic", e.gt_topic);
        add(ev, "--gt-columns", e.gt_columns);
        add(ev, "--gt-calib", e.gt_calib);
        add(ev, "--gt-times", e.gt_times);
        add(ev, "--align", e.align);
        // eval's --origin places geodetic ground truth (GNSS logs, NavSatFix bags).
        if (e.gt_format == "gnss-csv" || io::looksLikeBag(e.gt)) add(ev, "--origin", e.origin);
        steps.push_back({e.name + ": eval", ev, dir + "/eval", "summary.json", hash});
    }
    if (!e.buildings.empty()) {
        std::vector<std::string> sk = {"skyplot", "--buildings", e.buildings, "--trajectory", e.skyplot_trajectory,
                                       "--quiet", "--out", dir + "/skyplot"};
        add(sk, "--ground-field", e.ground_field);
        add(sk, "--origin", e.origin);
        steps.push_back({e.name + ": skyplot", sk, dir + "/skyplot", "summary.json", hash});
    }
    return steps;
}

// Runs one entry's steps in order; records DIR/NAME/entry.json (status, exit code, last error).
json runEntry(const Entry& e, const std::string& out, Runner& runner, const std::string& build) {
    const std::string dir = out + "/" + e.name;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir, "cannot create folder: " + ec.message());
    const std::string hash = hexHash(e, build);
    if (!e.config_yaml.empty()) io::writeFilesAtomically(dir, {{"config.yaml", e.config_yaml}});
    json j;
    j["name"] = e.name;
    j["index"] = e.index;
    j["hash"] = hash;
    j["status"] = "ok";
    double seconds = 0.0;
    bool all_cached = true;
    for (const Step& s : entrySteps(e, dir, hash)) {
        const StepResult r = runner.tryRun(s);
        seconds += r.seconds;
        all_cached = all_cached && r.cached;
        if (!r.ok) {
            j["status"] = "failed";
            j["failed_step"] = s.label;
            j["exit_code"] = r.exit_code;
            j["error"] = r.last_line;
            j["log"] = r.log;
            break;
        }
    }
    if (j["status"] == "ok" && all_cached) j["status"] = "skipped";  // complete from an earlier run
    if (!j.contains("exit_code")) j["exit_code"] = 0;
    j["seconds"] = seconds;
    io::writeFilesAtomically(dir, {{"entry.json", j.dump(2) + "\n"}});
    return j;
}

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
};
const std::vector<Column>& columns() {
    static const std::vector<Column> c = {
        {"lateral m", "lateral", "mean"},         {"longitudinal m", "longitudinal", "mean"},
        {"altitude m", "altitude", "mean"},       {"2D paper m", "paper_2d", "mean"},
        {"3D paper m", "paper_3d", "mean"},       {"3D gradient paper m/s", "paper_gradient_3d", ""},
        {"3D Euclidean m", "error_3d", "mean"},   {"reliability m", "reliability", "mean"},
        {"coverage C_p√U", "coverage", ""},       {"coverage 95 % radius", "coverage_95", ""},
        {"ATE RMSE m", "ate_rmse_m", ""},         {"KITTI drift %", "kitti_t_err_pct", ""},
    };
    return c;
}

std::string fmt(double v, int prec = 2) {
    if (!std::isfinite(v)) return "–";
    std::ostringstream s;
    s << std::fixed << std::setprecision(prec) << v;
    return s.str();
}

// DIR/batch.json and DIR/batch.md from the finished entries.
json aggregate(const std::vector<Entry>& entries, const std::string& out, const std::string& manifest) {
    json all = json::array(), failures = json::array();
    std::map<std::string, std::vector<const json*>> by_urban, by_traffic;
    std::ostringstream md;
    md << "# ndtslam batch: " << manifest << "\n\n"
       << "Per drive, means over its epochs (the paper's Tables 2-7 layout; errors in ENU against the ground truth).\n\n"
       << "| drive | status | urbanization | traffic |";
    for (const auto& c : columns()) md << ' ' << c.title << " |";
    md << "\n|---|---|---|---|";
    for (std::size_t k = 0; k < columns().size(); ++k) md << "---:|";
    md << "\n";
    std::vector<json> rows;
    for (const Entry& e : entries) {
        const std::string dir = out + "/" + e.name;
        json st = readJsonFile(dir + "/entry.json");
        json row;
        row["name"] = e.name;
        row["index"] = e.index;
        row["status"] = st.is_object() && st.contains("status") ? st["status"] : json("not run");
        if (st.is_object() && st["status"] == "failed") {
            row["exit_code"] = st["exit_code"];
            row["error"] = st["error"];
            row["failed_step"] = st["failed_step"];
            failures.push_back({{"name", e.name}, {"index", e.index}, {"step", st["failed_step"]},
                                {"exit_code", st["exit_code"]}, {"error", st["error"]}});
        }
        const json run = readJsonFile(dir + "/run/run.json");
        const json ev = readJsonFile(dir + "/eval/summary.json");
        const json sky = readJsonFile(dir + "/skyplot/summary.json");
        const bool ok = row["status"] == "ok" || row["status"] == "skipped";
        if (ok && run.is_object()) {
            row["scans"] = run["scans"];
            row["scans_per_s"] = run["scans_per_s"];
            if (run.contains("traffic_class")) {
                row["traffic_class"] = run["traffic_class"];
                row["traffic_mean_vehicles"] = run["traffic_mean_vehicles"];
            }
        }
        if (ok && sky.is_object()) {
            row["urbanization_deg"] = sky["urbanization_deg"];
            row["urbanization_class"] = sky["class"];
        }
        if (ok && ev.is_object())
            for (const auto& c : columns()) {
                const double v = report::jsonNumber(ev, c.key, c.sub);
                row["metrics"][std::string(c.key) + (c.sub[0] ? std::string("_") + c.sub : "")] =
                    std::isfinite(v) ? json(v) : json();
            }
        rows.push_back(row);
    }
    for (const json& row : rows) {
        auto s = [&](const char* k) { return row.contains(k) && row[k].is_string() ? row[k].get<std::string>() : std::string("–"); };
        md << "| " << row["name"].get<std::string>() << " | " << row["status"].get<std::string>() << " | "
           << (row.contains("urbanization_deg") ? fmt(row["urbanization_deg"].get<double>(), 1) + "° " + s("urbanization_class") : "–")
           << " | " << s("traffic_class") << " |";
        for (const auto& c : columns()) {
            const std::string key = std::string(c.key) + (c.sub[0] ? std::string("_") + c.sub : "");
            const double v = row.contains("metrics") && row["metrics"].contains(key) && row["metrics"][key].is_number()
                                 ? row["metrics"][key].get<double>() : NAN;
            md << ' ' << fmt(v, std::string(c.key).find("gradient") != std::string::npos ? 3 : 2) << " |";
        }
        md << "\n";
        all.push_back(row);
    }
    for (const json& row : rows) {
        if (!row.contains("metrics")) continue;
        if (row.contains("urbanization_class")) by_urban[row["urbanization_class"].get<std::string>()].push_back(&row);
        if (row.contains("traffic_class")) by_traffic[row["traffic_class"].get<std::string>()].push_back(&row);
    }
    // Figures 14-15 across the fleet: means of the drives' means by class.
    auto groups = [&](const std::map<std::string, std::vector<const json*>>& g, const char* title, json& dst) {
        md << "\n## Means by " << title << "\n\n| " << title << " | drives | lateral m | longitudinal m | altitude m | 3D paper m | 3D gradient paper m/s | 3D Euclidean m |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
        for (const auto& [cls, members] : g) {
            json m;
            m["drives"] = members.size();
            md << "| " << cls << " | " << members.size() << " |";
            for (const char* key : {"lateral_mean", "longitudinal_mean", "altitude_mean", "paper_3d_mean", "paper_gradient_3d",
                                    "error_3d_mean"}) {
                double s = 0.0;
                int n = 0;
                for (const json* r : members) {
                    const json& rm = (*r)["metrics"];
                    if (rm.contains(key) && rm[key].is_number()) s += rm[key].get<double>(), ++n;
                }
                const double mean = n ? s / n : NAN;
                m[key] = n ? json(mean) : json();
                md << ' ' << fmt(mean, std::string(key).find("gradient") != std::string::npos ? 3 : 2) << " |";
            }
            md << "\n";
            dst[cls] = m;
        }
        if (g.empty()) md << "| (no drive with this class) | | | | | | | |\n";
    };
    json by_u = json::object(), by_t = json::object();
    groups(by_urban, "urbanization", by_u);
    groups(by_traffic, "traffic", by_t);
    md << "\n## Failures\n\n";
    if (failures.empty()) md << "None.\n";
    for (const auto& f : failures)
        md << "- " << f["name"].get<std::string>() << " (#" << f["index"].get<int>() << "), " << f["step"].get<std::string>()
           << ", exit " << f["exit_code"].get<int>() << ": " << f["error"].get<std::string>() << "\n";
    json j;
    j["manifest"] = manifest;
    j["drives"] = all.size();
    j["entries"] = all;
    j["by_urbanization"] = by_u;
    j["by_traffic"] = by_t;
    j["failures"] = failures;
    io::writeFilesAtomically(out, {{"batch.json", j.dump(2) + "\n"}, {"batch.md", md.str()}});
    return j;
}

int selectOnly(const std::vector<Entry>& entries, const std::string& only) {
    for (const Entry& e : entries)
        if (e.name == only) return e.index;
    char* end = nullptr;
    const long v = std::strtol(only.c_str(), &end, 10);
    if (end != only.c_str() && *end == '\0' && v >= 0 && v < long(entries.size())) return int(v);
    throw Error("--only", "'" + only + "' is neither a drive name nor an index 0-" + std::to_string(entries.size() - 1));
}

std::string runCapture(const std::string& cmd, int& rc) {
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) {
        rc = -1;
        return out;
    }
    char buf[512];
    while (std::fgets(buf, sizeof(buf), p)) out += buf;
    const int status = pclose(p);
    rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

// Slurm: one array task per entry (`batch --only $SLURM_ARRAY_TASK_ID`) and an aggregation
// job after all of them (afterany: failed entries are part of the result). Assumes that DIR,
// the manifest, its inputs and this executable are on a filesystem shared by the nodes.
int submitSlurm(const BatchOptions& o, const std::vector<Entry>& entries) {
    const std::string exe = selfPath(), manifest = fs::absolute(o.manifest).string(), out = fs::absolute(o.out).string();
    const std::string dir = out + "/slurm";
    std::ostringstream common;
    common << "#SBATCH --cpus-per-task=" << o.cpus_per_task << "\n#SBATCH --time=" << o.time << "\n";
    if (!o.partition.empty()) common << "#SBATCH --partition=" << o.partition << "\n";
    std::ostringstream array, agg;
    array << "#!/bin/sh\n#SBATCH --job-name=ndtslam-batch\n#SBATCH --array=0-" << entries.size() - 1 << "\n"
          << common.str() << "#SBATCH --output=" << dir << "/entry-%a.out\n"
          << "# One drive per array task; ndtslam records failures in DIR/NAME/entry.json.\n"
          << "exec " << quote(exe) << " batch " << quote(manifest) << " --out " << quote(out)
          << " --only \"$SLURM_ARRAY_TASK_ID\" --quiet\n";
    agg << "#!/bin/sh\n#SBATCH --job-name=ndtslam-aggregate\n" << common.str() << "#SBATCH --output=" << dir
        << "/aggregate.out\nexec " << quote(exe) << " batch " << quote(manifest) << " --out " << quote(out)
        << " --aggregate --quiet\n";
    if (o.dry_run) {
        std::cout << "# " << dir << "/array.sbatch\n" << array.str() << "\n# " << dir << "/aggregate.sbatch\n" << agg.str()
                  << "\n# submit:\nsbatch --parsable " << dir << "/array.sbatch\nsbatch --parsable --dependency=afterany:ARRAY_JOB_ID "
                  << dir << "/aggregate.sbatch\n";
        return 0;
    }
    io::writeFilesAtomically(dir, {{"array.sbatch", array.str()}, {"aggregate.sbatch", agg.str()}});
    int rc = 0;
    const std::string id = runCapture("sbatch --parsable " + quote(dir + "/array.sbatch") + " 2>&1", rc);
    if (rc != 0 || id.empty()) throw Error("sbatch", "could not submit the array job: " + id);
    const std::string array_id = id.substr(0, id.find(';'));
    const std::string id2 = runCapture("sbatch --parsable --dependency=afterany:" + array_id + " " +
                                           quote(dir + "/aggregate.sbatch") + " 2>&1", rc);
    if (rc != 0 || id2.empty()) throw Error("sbatch", "could not submit the aggregation job: " + id2);
    std::cout << "array job " << array_id << " (" << entries.size() << " tasks), aggregation job "
              << id2.substr(0, id2.find(';')) << " -> " << out << "/batch.md\n";
    return 0;
}

int runBatch(const BatchOptions& o) {
    if (o.manifest.empty()) throw Error("MANIFEST", "a manifest file is required");
    if (o.out.empty()) throw Error("--out", "is required");
    if (o.jobs < 1 || o.jobs > 256) throw Error("--jobs", "must be 1-256");
    if (o.cpus_per_task < 1) throw Error("--cpus-per-task", "must be at least 1");
    const std::vector<Entry> entries = readManifest(o.manifest);  // every error before any work
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec || !fs::is_directory(o.out, ec)) throw Error(o.out, "cannot create output folder");
    const std::string out = fs::absolute(o.out).string();
    if (o.slurm) return submitSlurm(o, entries);
    if (o.aggregate) {
        const json j = aggregate(entries, out, o.manifest);
        if (!o.quiet) std::cerr << "ndtslam batch: aggregated " << j["drives"].get<std::size_t>() << " drives -> " << out << "/batch.md\n";
        return j["failures"].empty() ? 0 : 1;
    }
    std::vector<const Entry*> todo;
    if (!o.only.empty()) {
        todo.push_back(&entries[std::size_t(selectOnly(entries, o.only))]);
    } else {
        for (const Entry& e : entries) todo.push_back(&e);
    }
    std::size_t steps = 0;
    for (const Entry* e : todo) steps += 1 + (e->gt.empty() ? 0 : 1) + (e->buildings.empty() ? 0 : 1);
    if (!o.quiet)
        std::cerr << "ndtslam batch: " << todo.size() << " drives, " << steps << " steps on " << o.jobs << " jobs -> " << out << "\n";
    const auto t0 = std::chrono::steady_clock::now();
    Runner runner(o.quiet, steps);
    std::atomic<std::size_t> next{0}, failed{0};
    std::mutex err_mutex;
    std::string fatal;
    auto worker = [&] {
        for (std::size_t i = next++; i < todo.size(); i = next++) {
            try {
                const json j = runEntry(*todo[i], out, runner, runner.build());
                if (j["status"] == "failed") {
                    ++failed;
                    if (!o.quiet) {
                        std::lock_guard<std::mutex> lock(err_mutex);
                        std::cerr << "ndtslam batch: " << todo[i]->name << " failed (exit " << j["exit_code"].get<int>()
                                  << "): " << j["error"].get<std::string>() << "\n";
                    }
                }
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(err_mutex);
                if (fatal.empty()) fatal = e.what();
            }
        }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < std::min<int>(o.jobs, int(todo.size())); ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (!fatal.empty()) throw Error("ndtslam batch", fatal);
    if (o.only.empty()) aggregate(entries, out, o.manifest);
    if (!o.quiet) {
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cerr << "ndtslam batch: " << todo.size() - failed << " of " << todo.size() << " drives done in " << std::fixed
                  << std::setprecision(1) << sec << " s" << (o.only.empty() ? " -> " + out + "/batch.md" : "") << "\n";
    }
    return failed == 0 ? 0 : 1;
}

}  // namespace

Action addBatchCommand(CLI::App& app) {
    auto o = std::make_shared<BatchOptions>();
    CLI::App* sub = app.add_subcommand("batch", "Many drives from a manifest: run + eval (+ skyplot), locally or on Slurm");
    sub->add_option("MANIFEST", o->manifest, "YAML list of drives (name, input, gt, buildings, origin, config ...)");
    sub->add_option("--out", o->out, "output folder: one subfolder a drive, batch.json, batch.md");
    sub->add_option("--jobs", o->jobs, "drives at a time (default 1)");
    sub->add_option("--only", o->only, "one drive, by name or 0-based index (what a Slurm array task runs)");
    sub->add_flag("--aggregate", o->aggregate, "only rebuild batch.json / batch.md from finished drives");
    sub->add_flag("--slurm", o->slurm, "submit as a Slurm job array plus an aggregation job (shared filesystem)");
    sub->add_option("--partition", o->partition, "Slurm partition");
    sub->add_option("--time", o->time, "Slurm time limit per drive (default 01:00:00)");
    sub->add_option("--cpus-per-task", o->cpus_per_task, "Slurm CPUs per drive (default 1)");
    sub->add_flag("--dry-run", o->dry_run, "with --slurm: print the scripts and sbatch commands, submit nothing");
    sub->add_flag("--quiet", o->quiet, "no progress on stderr");
    return [o] { return runBatch(*o); };
}

}  // namespace ndtslam::app
