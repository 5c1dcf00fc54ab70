// `ndtslam batch MANIFEST --out DIR`: many drives, each run + eval (+ skyplot), locally N at a
// time or as a Slurm job array, resumable, aggregated into the paper's tables across a fleet.
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "batch.hpp"
#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"
#include "ndtslam/io/rosbag_io.hpp"
#include "ndtslam/io/files.hpp"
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
    const std::string hash = entryHash(e, build);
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
        for (std::size_t i = next++; i < todo.size() && !stopRequested(); i = next++) {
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
    if (stopRequested()) throw Interrupted(kResumeHint);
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
