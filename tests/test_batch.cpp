// `ndtslam batch`, locally: a failing drive is recorded and the rest finish, a second
// run skips finished drives, manifest errors name the entry and field before any work.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_util.hpp"

using namespace ndtslam::test;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string kittiEntry(const std::string& name, int start, const std::string& extra = "", int count = 8) {
    const std::string s = dataPath("kitti00/seq");
    return "- name: " + name + "\n  input: " + s + "\n  start: " + std::to_string(start) +
           "\n  count: " + std::to_string(count) + "\n  gt: " + s +
           "/poses.txt\n  gt_format: kitti\n  gt_calib: " + s + "/calib.txt\n  gt_times: " + s + "/times.txt\n" + extra;
}

// Three drives: two KITTI slices (one in paper mode with a config override) and one whose
// second scan is truncated.
std::string manifest(const TempDir& d) {
    fs::create_directories(d.file("broken"));
    fs::copy_file(dataPath("kitti00/seq/velodyne/000000.bin"), d.file("broken/000000.bin"));
    writeFile(d.file("broken/000001.bin"), readFile(dataPath("kitti00/seq/velodyne/000001.bin")).substr(0, 1001));
    const std::string m = kittiEntry("a", 0) + "- name: broken\n  input: broken\n" +
                          kittiEntry("b", 10, "  mode: paper\n  config: {odometry: {voxel: 0.3}}\n");
    writeFile(d.file("drives.yaml"), m);
    return d.file("drives.yaml");
}

// Runs `ndtslam ARGS...` with its stderr read line by line; SIGINT goes to it once a line
// holds `signal_after`. Returns the exit code (-1 when a signal ended it) and the stderr text.
std::pair<int, std::string> runAndInterrupt(const std::vector<std::string>& args, const std::string& signal_after) {
    int fds[2];
    if (pipe(fds) != 0) return {-1, "pipe failed"};
    const pid_t pid = fork();
    if (pid == 0) {
        dup2(fds[1], 2);
        close(fds[0]);
        close(fds[1]);
        std::vector<char*> argv;
        const std::string exe = binaryPath();
        argv.push_back(const_cast<char*>(exe.c_str()));
        for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(exe.c_str(), argv.data());
        _exit(127);
    }
    close(fds[1]);
    FILE* err = fdopen(fds[0], "r");
    std::string text, line;
    bool sent = false;
    for (int c; (c = std::fgetc(err)) != EOF;) {
        line.push_back(char(c));
        if (c != '\n') continue;
        text += line;
        if (!sent && line.find(signal_after) != std::string::npos) sent = kill(pid, SIGINT) == 0;
        line.clear();
    }
    std::fclose(err);
    int status = 0;
    waitpid(pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text + line};
}

}  // namespace

// SIGINT once the first step is done: the batch stops (the step in progress may finish, no new
// one starts), exits 130 saying how to resume, and the same command again resumes with the
// finished steps kept.
TEST(Batch, AnInterruptStopsTheBatchAndTheSameCommandResumes) {
    TempDir d;
    // c is the whole test sequence: were the signal late, its run would still be in progress.
    writeFile(d.file("m.yaml"), kittiEntry("a", 0) + kittiEntry("c", 0, "", 31));
    const std::vector<std::string> args = {"batch", d.file("m.yaml"), "--out", d.file("out"), "--jobs", "1"};
    const auto [code, err] = runAndInterrupt(args, "[1/");
    EXPECT_EQ(code, 130) << err;
    EXPECT_NE(err.find("ndtslam: interrupted: stopped on request; finished steps are kept: the same command "
                       "again resumes"),
              std::string::npos)
        << err;
    EXPECT_TRUE(fs::exists(d.file("out/a/run/run.json")));
    EXPECT_FALSE(fs::exists(d.file("out/c/run/run.json")));  // never started
    EXPECT_FALSE(fs::exists(d.file("out/batch.json")));      // no aggregate of a partial batch
    auto again = runCommand("batch '" + d.file("m.yaml") + "' --out '" + d.file("out") + "' --jobs 1");
    EXPECT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.err.find("(cached)"), std::string::npos) << again.err;  // a's run kept
    EXPECT_EQ(json::parse(readFile(d.file("out/batch.json")))["entries"].size(), 2u);
}

TEST(Batch, AFailingDriveIsRecordedTheOthersFinishAndARerunSkipsThem) {
    TempDir d;
    const std::string m = manifest(d), out = d.file("out");
    auto r = runCommand("batch '" + m + "' --out '" + out + "' --jobs 2");
    EXPECT_EQ(r.exit_code, 1) << r.err;  // one drive failed
    const json b = json::parse(readFile(out + "/batch.json"));
    ASSERT_EQ(b["entries"].size(), 3u);
    EXPECT_EQ(b["entries"][0]["status"], "ok");
    EXPECT_EQ(b["entries"][1]["status"], "failed");
    EXPECT_EQ(b["entries"][1]["exit_code"], 2);
    EXPECT_NE(b["entries"][1]["error"].get<std::string>().find("000001.bin"), std::string::npos);
    EXPECT_EQ(b["entries"][2]["status"], "ok");
    ASSERT_EQ(b["failures"].size(), 1u);
    EXPECT_EQ(b["failures"][0]["name"], "broken");
    // Each finished drive: its run (8 scans, the manifest's mode and config, the input hash in
    // run.json) and eval against KITTI's poses.
    const json ra = json::parse(readFile(out + "/a/run/run.json"));
    const json rb = json::parse(readFile(out + "/b/run/run.json"));
    EXPECT_EQ(ra["scans"], 8);
    EXPECT_EQ(rb["config"]["mode"], "paper");
    EXPECT_DOUBLE_EQ(rb["config"]["odometry"]["voxel"].get<double>(), 0.3);
    EXPECT_EQ(ra["meta"]["batch_hash"], json::parse(readFile(out + "/a/entry.json"))["hash"]);
    const json ea = json::parse(readFile(out + "/a/eval/summary.json"));
    EXPECT_EQ(b["entries"][0]["metrics"]["error_3d_mean"], ea["error_3d"]["mean"]);
    // KITTI 00's first steps are under-estimated by every NDT (test_odometry): 0.51 m measured.
    EXPECT_LT(ea["error_3d"]["mean"].get<double>(), 0.7);
    const std::string md = readFile(out + "/batch.md");
    EXPECT_NE(md.find("| a | ok |"), std::string::npos) << md;
    EXPECT_NE(md.find("## Means by traffic"), std::string::npos);
    EXPECT_NE(md.find("- broken (#1), broken: run, exit 2"), std::string::npos) << md;

    // Rerun: the two finished drives are skipped (outputs untouched), the broken one is retried.
    const auto stamp = fs::last_write_time(out + "/a/run/run.json");
    r = runCommand("batch '" + m + "' --out '" + out + "'");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(fs::last_write_time(out + "/a/run/run.json"), stamp);
    const json b2 = json::parse(readFile(out + "/batch.json"));
    EXPECT_EQ(b2["entries"][0]["status"], "skipped");
    EXPECT_EQ(b2["entries"][2]["status"], "skipped");
    EXPECT_EQ(b2["entries"][1]["status"], "failed");
    // A changed input reruns that drive only: fix the broken scan.
    fs::copy_file(dataPath("kitti00/seq/velodyne/000001.bin"), d.file("broken/000001.bin"), fs::copy_options::overwrite_existing);
    r = runCommand("batch '" + m + "' --out '" + out + "' --only broken");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(readFile(out + "/broken/entry.json"))["status"], "ok");
    // --aggregate rebuilds the tables from the finished drives.
    fs::remove(out + "/batch.md");
    r = runCommand("batch '" + m + "' --out '" + out + "' --aggregate");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(readFile(out + "/batch.md").find("| broken | ok |"), std::string::npos);
    // --only by index is what a Slurm array task runs.
    r = runCommand("batch '" + m + "' --out '" + out + "' --only 0");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(readFile(out + "/a/entry.json"))["status"], "skipped");
}

TEST(Batch, SlurmDryRunPrintsTheArrayAndTheDependentAggregation) {
    TempDir d;
    const std::string m = manifest(d);
    const auto r = runCommand("batch '" + m + "' --out '" + d.file("o") + "' --slurm --dry-run --partition gpu --time 00:30:00 --cpus-per-task 2");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("#SBATCH --array=0-2"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--only \"$SLURM_ARRAY_TASK_ID\""), std::string::npos);
    EXPECT_NE(r.out.find("#SBATCH --partition=gpu"), std::string::npos);
    EXPECT_NE(r.out.find("#SBATCH --time=00:30:00"), std::string::npos);
    EXPECT_NE(r.out.find("#SBATCH --cpus-per-task=2"), std::string::npos);
    EXPECT_NE(r.out.find("--dependency=afterany:"), std::string::npos);
    EXPECT_NE(r.out.find("--aggregate"), std::string::npos);
    EXPECT_FALSE(fs::exists(d.file("o") + "/slurm/array.sbatch"));  // dry run: nothing written
}

TEST(Batch, ManifestErrorsNameTheEntryAndFieldBeforeAnyWork) {
    TempDir d;
    const std::string s = dataPath("kitti00/seq");
    struct Case {
        std::string yaml, needle;
    };
    const std::vector<Case> cases = {
        {"", "expected a list of drives"},
        {"name: a\n", "expected a list of drives"},
        {"- input: " + s + "\n", "entry 0: field 'name' is required"},
        {"- name: a\n", "entry 'a' (#0): field 'input' is required"},
        {"- name: a\n  input: nowhere\n", "entry 'a' (#0): field 'input': no such file or folder"},
        {"- name: a\n  input: " + s + "\n- name: a\n  input: " + s + "\n", "entry 'a' (#1): field 'name': 'a' appears twice"},
        {"- name: a/b\n  input: " + s + "\n", "field 'name': only letters"},
        {"- name: a\n  input: " + s + "\n  colour: red\n", "unknown field 'colour'"},
        {"- name: a\n  input: " + s + "\n  gt: " + s + "/poses.txt\n  gt_format: xyz\n", "field 'gt_format'"},
        {"- name: a\n  input: " + s + "\n  count: -3\n", "field 'count': must be >= 0"},
        {"- name: a\n  input: " + s + "\n  origin: [95, 0, 0]\n", "field 'origin'"},
        {"- name: a\n  input: " + s + "\n  config: {odometry: {voxel: -1}}\n", "entry 'a' (#0): config: odometry.voxel"},
        {"- name: a\n  input: " + s + "\n  config: {no_such_key: 1}\n", "unknown key 'no_such_key'"},
        {"- name: a\n  input: " + s + "\n  mode: fast\n", "unknown mode 'fast'"},
        {"- name: a\n  input: " + s + "\n  buildings: " + s + "/calib.txt\n", "'buildings' needs a TUM trajectory"},
        {"- name: a\n  input: " + s + "\n  gt_topic: /x\n", "need a 'gt'"},
        {"- [unclosed\n", "not valid YAML"},
        {"- name: a\n  input: " + s + "\n  [x]: 1\n", "field names must be plain names"},
    };
    for (const auto& c : cases) {
        writeFile(d.file("m.yaml"), c.yaml);
        const auto r = runCommand("batch '" + d.file("m.yaml") + "' --out '" + d.file("out") + "'");
        EXPECT_EQ(r.exit_code, 2) << c.yaml << "\n" << r.err;
        EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.yaml << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(fs::exists(d.file("out"))) << c.yaml;  // nothing started
    }
    writeFile(d.file("m.yaml"), "- name: a\n  input: " + s + "\n");
    auto r = runCommand("batch '" + d.file("m.yaml") + "' --out '" + d.file("out") + "' --only z");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--only"), std::string::npos);
    r = runCommand("batch '" + d.file("nope.yaml") + "' --out '" + d.file("out") + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("no such manifest"), std::string::npos);
}
