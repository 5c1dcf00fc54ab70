// The batch manifest: a YAML list of drives, each checked before any work starts.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <set>
#include <sstream>

#include "batch.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/pipeline/config_yaml.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;

namespace {

const std::set<std::string>& knownKeys() {
    static const std::set<std::string> k = {
        "name",     "input",     "topic",     "start",        "count",
        "gt",       "gt_format", "gt_topic",  "gt_columns",   "gt_calib",
        "gt_times", "align",     "buildings", "ground_field", "skyplot_trajectory",
        "origin",   "mode",      "config"};
    return k;
}

// The fields of one entry, with errors that name the manifest, the entry and the field.
class EntryReader {
  public:
    EntryReader(const YAML::Node& n, const std::string& manifest, std::size_t i)
        : n_(n),
          base_(fs::absolute(manifest).parent_path()),
          where_(manifest + ": entry " + std::to_string(i)) {}
    const std::string& where() const { return where_; }
    void named(const std::string& name, const std::string& manifest, std::size_t i) {
        where_ = manifest + ": entry '" + name + "' (#" + std::to_string(i) + ")";
    }
    [[noreturn]] void fail(const std::string& problem) const { throw Error(where_, problem); }
    bool has(const char* key) const { return bool(n_[key]); }

    std::string text(const char* key) const {
        if (!n_[key]) return "";
        try {
            return n_[key].as<std::string>();
        } catch (const YAML::Exception&) {
            fail("field '" + std::string(key) + "': expected a text value");
        }
    }
    // An existing file or folder, made absolute.
    std::string path(const char* key, bool required) const {
        const std::string v = text(key);
        if (v.empty()) {
            if (required) fail("field '" + std::string(key) + "' is required");
            return "";
        }
        const std::string a =
            fs::path(v).is_absolute() ? v : (base_ / v).lexically_normal().string();
        std::error_code ec;
        if (!fs::exists(a, ec))
            fail("field '" + std::string(key) + "': no such file or folder '" + a + "'");
        return a;
    }
    long whole(const char* key) const {  // -1 when absent
        if (!n_[key]) return -1;
        long v = 0;
        try {
            v = n_[key].as<long>();
        } catch (const YAML::Exception&) {
            fail("field '" + std::string(key) + "': expected a whole number");
        }
        if (v < 0) fail("field '" + std::string(key) + "': must be >= 0");
        return v;
    }
    std::string origin() const {  // "lat,lon,h" or ""
        if (!n_["origin"]) return "";
        std::vector<double> o;
        try {
            o = n_["origin"].as<std::vector<double>>();
        } catch (const YAML::Exception&) {
            fail("field 'origin': expected [lat, lon, h]");
        }
        if (o.size() != 3 || std::abs(o[0]) > 90.0 || std::abs(o[1]) > 180.0)
            fail("field 'origin': expected [lat, lon, h] in degrees and metres");
        std::ostringstream s;
        s << std::setprecision(12) << o[0] << ',' << o[1] << ',' << o[2];
        return s.str();
    }
    const YAML::Node& node() const { return n_; }

  private:
    const YAML::Node& n_;
    fs::path base_;
    std::string where_;
};

void readName(EntryReader& r, Entry& e, std::set<std::string>& names, const std::string& manifest) {
    e.name = r.text("name");
    if (!e.name.empty()) r.named(e.name, manifest, std::size_t(e.index));
    for (const auto& kv : r.node()) {
        if (!kv.first.IsScalar()) r.fail("field names must be plain names");
        if (!knownKeys().count(kv.first.Scalar()))
            r.fail("unknown field '" + kv.first.Scalar() + "'");
    }
    if (e.name.empty()) r.fail("field 'name' is required");
    for (char c : e.name)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.'))
            r.fail("field 'name': only letters, digits, '-', '_' and '.' (it names a folder)");
    if (e.name == "." || e.name == ".." || e.name == "slurm")
        r.fail("field 'name': '" + e.name + "' is reserved");
    if (!names.insert(e.name).second) r.fail("field 'name': '" + e.name + "' appears twice");
}

void readGroundTruth(const EntryReader& r, Entry& e) {
    e.gt = r.path("gt", false);
    e.gt_format = r.text("gt_format");
    if (!e.gt_format.empty() && e.gt_format != "tum" && e.gt_format != "kitti" &&
        e.gt_format != "gnss-csv")
        r.fail("field 'gt_format': expected tum, kitti or gnss-csv, got '" + e.gt_format + "'");
    if (e.gt.empty() && (!e.gt_format.empty() || r.has("gt_topic") || r.has("gt_columns")))
        r.fail("gt_format / gt_topic / gt_columns need a 'gt'");
    e.gt_topic = r.text("gt_topic");
    e.gt_columns = r.text("gt_columns");
    e.gt_calib = r.path("gt_calib", false);
    e.gt_times = r.path("gt_times", false);
    e.align = r.text("align");
    if (!e.align.empty() && e.align != "initial" && e.align != "se3" && e.align != "none")
        r.fail("field 'align': expected initial, se3 or none");
}

void readSkyplot(const EntryReader& r, Entry& e) {
    e.buildings = r.path("buildings", false);
    e.ground_field = r.text("ground_field");
    e.skyplot_trajectory = r.path("skyplot_trajectory", false);
    e.origin = r.origin();
    if (e.buildings.empty() || !e.skyplot_trajectory.empty()) return;
    if (e.gt.empty() || !(e.gt_format.empty() || e.gt_format == "tum"))
        r.fail(
            "'buildings' needs a TUM trajectory in ENU for the skyplot: give 'skyplot_trajectory' "
            "(or a TUM 'gt')");
    e.skyplot_trajectory = e.gt;  // the ground truth is in the ENU frame of `origin`
}

// The run's mode and config, loaded and range checked as `run --config` will.
void readRunConfig(const EntryReader& r, Entry& e) {
    e.mode = r.text("mode");
    try {
        std::optional<odometry::Mode> mode;
        if (!e.mode.empty()) mode = odometry::modeFromString(e.mode);
        const YAML::Node& config = r.node()["config"];
        if (config) {
            if (!config.IsMap()) r.fail("field 'config': expected a map of run settings");
            YAML::Emitter em;
            em << config;
            e.config_yaml = std::string(em.c_str()) + "\n";
        }
        pipeline::validateConfig(pipeline::configFromYaml(e.config_yaml, "config", mode).config,
                                 "config");
    } catch (const Error& ex) {
        if (std::string(ex.what()).rfind(r.where(), 0) == 0) throw;
        r.fail(ex.what());
    }
}

YAML::Node loadManifest(const std::string& path) {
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
    return root;
}

}  // namespace

std::vector<Entry> readManifest(const std::string& path) {
    const YAML::Node root = loadManifest(path);
    std::vector<Entry> out;
    std::set<std::string> names;
    for (std::size_t i = 0; i < root.size(); ++i) {
        const YAML::Node n = root[i];
        EntryReader r(n, path, i);
        if (!n.IsMap()) r.fail("expected a map with name and input");
        Entry e;
        e.index = int(i);
        readName(r, e, names, path);
        e.input = r.path("input", true);
        e.topic = r.text("topic");
        e.start = r.whole("start");
        e.count = r.whole("count");
        if (e.count == 0) r.fail("field 'count': must be positive");
        readGroundTruth(r, e);
        readSkyplot(r, e);
        readRunConfig(r, e);
        YAML::Emitter em;
        em << n;
        e.canonical = em.c_str();
        out.push_back(e);
    }
    return out;
}

namespace {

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
    if (!fs::is_directory(path, ec)) {
        file(path);
        return s.str();
    }
    std::vector<fs::path> files;
    for (const fs::path& d : {fs::path(path), fs::path(path) / "velodyne"})
        if (fs::is_directory(d, ec))
            for (const auto& e : fs::directory_iterator(d, ec))
                if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) file(f);
    return s.str();
}

}  // namespace

std::string entryHash(const Entry& e, const std::string& build) {
    std::uint64_t h = fnv(e.canonical);
    for (const std::string* p : {&e.input, &e.gt, &e.buildings, &e.skyplot_trajectory})
        if (!p->empty()) h = fnv(*p + "\n" + inputIdentity(*p), h);
    h = fnv(build, h);
    char buf[17];
    std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace ndtslam::app
