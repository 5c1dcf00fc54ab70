#pragma once
#include <atomic>
#include <mutex>
#include <string>

namespace ndtslam::app {

// Shell quoting with single quotes.
std::string quote(const std::string& s);
// This executable's path (/proc/self/exe).
std::string selfPath();
// The data the demo reads: share/ndtslam/data beside the executable (the build tree) or one
// folder up (an installation); "" when neither exists.
std::string dataFolder();
// A whole text file ("" when missing).
std::string readText(const std::string& path);

// One child-process step of `demo` and `batch`: `ndtslam ARGS` writing into `out`.
struct Step {
    std::string label, args, out, done_file;  // done_file: proof that `out` is complete
    std::string key = "";                     // extra cache key (e.g. a hash of the inputs)
};

struct StepResult {
    bool ok = false, cached = false;
    int exit_code = 0;
    std::string last_line, log;  // the last non-empty line of the step's output, its log file
    double seconds = 0.0;
};

// Runs steps as child processes of this executable. A step is skipped when its output is
// complete from the same command line, executable (time stamp and size: a rebuilt ndtslam
// redoes everything) and key; the stamp is stored beside the output as OUT.cmd.
class Runner {
public:
    Runner(std::string exe, bool quiet, std::size_t total);
    StepResult tryRun(const Step& s);
    void run(const Step& s);  // throws Error naming the step on failure
    const std::string& build() const { return build_; }

private:
    std::string exe_, build_;
    bool quiet_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::mutex mutex_;
};

}  // namespace ndtslam::app
