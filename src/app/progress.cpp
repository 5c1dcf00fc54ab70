#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace ndtslam::app {

Progress::Progress(std::size_t total, bool quiet)
    : total_(total), enabled_(!quiet && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(std::size_t done) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double el = std::chrono::duration<double>(now - start_).count();
    const double rate = el > 0 ? double(done) / el : 0.0;
    const double eta = rate > 0 ? double(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "\r  scans %zu/%zu  %.1f scans/s  ETA %dm%02ds   ", done, total_, rate,
                 int(eta) / 60, int(eta) % 60);
    std::fflush(stderr);
}

void Progress::finish() {
    if (enabled_) std::fprintf(stderr, "\n");
}

}  // namespace ndtslam::app
