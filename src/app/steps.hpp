#pragma once
#include <atomic>
#include <mutex>
#include <string>
#include <vector>

namespace ndtslam::app {

// Shell quoting with single quotes.
std::string quote(const std::string& s);
// `ndtslam ARGS` as a shell command line (quoted where needed), for logs and cache stamps.
std::string commandLine(const std::vector<std::string>& args);
// This executable's path (/proc/self/exe).
std::string selfPath();
// The data the demo reads: share/ndtslam/data beside the executable (the build tree) or one
// folder up (an installation); "" when neither exists.
std::string dataFolder();
// A whole text file ("" when missing).
std::string readText(const std::string& path);

// What an interrupted demo or batch says: finished steps are kept and not redone.
inline constexpr const char* kResumeHint =
    "stopped on request; finished steps are kept: the same command again resumes";

// One step of `demo` and `batch`: the command `ndtslam ARGS`, writing into `out`.
struct Step {
    std::string label;
    std::vector<std::string> args;
    std::string out, done_file;  // done_file: proof that `out` is complete
    std::string key = "";        // extra cache key (e.g. a hash of the inputs)
};

struct StepResult {
    bool ok = false, cached = false;
    int exit_code = 0;
    std::string last_line, log;  // the step's error line, its log file (OUT.log)
    double seconds = 0.0;
};

// Runs steps in this process (app::runInProcess: the same code as the command line, on any
// number of threads at once). A step is skipped when its output is complete from the same
// command line, executable (time stamp and size: a rebuilt ndtslam redoes everything) and key;
// the stamp is stored beside the output as OUT.cmd.
class Runner {
public:
    Runner(bool quiet, std::size_t total);
    StepResult tryRun(const Step& s);
    void run(const Step& s);  // throws Error naming the step on failure
    const std::string& build() const { return build_; }

private:
    std::string build_;
    bool quiet_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::mutex mutex_;
};

}  // namespace ndtslam::app
