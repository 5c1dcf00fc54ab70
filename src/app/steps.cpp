#include "steps.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"

namespace ndtslam::app {

namespace fs = std::filesystem;

std::string quote(const std::string& s) {
    std::string o = "'";
    for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return o + "'";
}

std::string commandLine(const std::vector<std::string>& args) {
    static const char* kPlain = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=,:+";
    std::string line = "ndtslam";
    for (const std::string& a : args)
        line += " " + (!a.empty() && a.find_first_not_of(kPlain) == std::string::npos ? a : quote(a));
    return line;
}

std::string selfPath() {
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
    if (n <= 0) throw Error("/proc/self/exe", "cannot find the ndtslam executable");
    return std::string(buf, std::size_t(n));
}

std::string dataFolder() {
    std::error_code ec;
    const fs::path exe = fs::path(selfPath()).parent_path();
    for (const fs::path& d : {exe / "share/ndtslam/data", exe.parent_path() / "share/ndtslam/data"})
        if (fs::is_directory(d, ec)) return fs::canonical(d, ec).string();
    return "";
}

std::string readText(const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

Runner::Runner(bool quiet, std::size_t total) : quiet_(quiet), total_(total) {
    std::error_code ec;
    const std::string exe = selfPath();
    const auto t = fs::last_write_time(exe, ec).time_since_epoch().count();
    build_ = std::to_string(t) + " " + std::to_string(fs::file_size(exe, ec));
}

StepResult Runner::tryRun(const Step& s) {
    if (stopRequested()) throw Interrupted(kResumeHint);
    StepResult r;
    const std::string cmd = commandLine(s.args);
    const std::string stamp = s.out + ".cmd";
    const std::string stamp_text = cmd + "\n# executable " + build_ + "\n" + (s.key.empty() ? "" : "# key " + s.key + "\n");
    const auto t0 = std::chrono::steady_clock::now();
    r.log = s.out + ".log";
    r.cached = fs::exists(s.out + "/" + s.done_file) && readText(stamp) == stamp_text;
    r.ok = true;
    if (!r.cached) {
        std::error_code ec;
        fs::remove(stamp, ec);  // an interrupted or failed step must not look complete
        fs::create_directories(fs::path(s.out).parent_path(), ec);  // for OUT.log and OUT.cmd
        std::string error;
        r.exit_code = runInProcess(s.args, error);
        r.ok = r.exit_code == 0;
        if (!error.empty()) r.last_line = "ndtslam: " + error;
        std::ofstream(r.log) << cmd << "\n" << (r.last_line.empty() ? "" : r.last_line + "\n");
        if (r.ok) std::ofstream(stamp) << stamp_text;
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::size_t k = ++done_;
    if (!quiet_) {
        std::lock_guard<std::mutex> lock(mutex_);
        std::cerr << "  [" << k << "/" << total_ << "] " << s.label << (r.cached ? "  (cached)" : "")
                  << (r.ok ? "" : "  FAILED") << "  " << std::fixed << std::setprecision(1) << r.seconds << " s\n";
    }
    return r;
}

void Runner::run(const Step& s) {
    const StepResult r = tryRun(s);
    if (!r.ok) throw Error(s.label, "failed: " + r.last_line + " (log: " + r.log + ")");
}

}  // namespace ndtslam::app
