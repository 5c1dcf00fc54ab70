#include "ndtslam/core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace ndtslam {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void onStopSignal(int signal) {
    g_stop.store(true);
    std::signal(signal, SIG_DFL);  // a second one ends the program at once
}

}  // namespace

void requestStop() { g_stop.store(true); }

bool stopRequested() { return g_stop.load(); }

void clearStopRequest() { g_stop.store(false); }

void throwIfStopRequested() {
    if (g_stop.load()) throw Interrupted();
}

void installStopHandlers() {
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
    std::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace ndtslam
