#pragma once
// A stop the user asked for (SIGINT, SIGTERM). The library's long loops (a run's scans, a
// simulation's scans, the steps of demo and batch) check it and throw Interrupted, so that the
// outputs in progress are removed as for any other error. Nothing here installs a handler: the
// program does (installStopHandlers), a library user may call requestStop itself.
#include <string>

#include "ndtslam/core/error.hpp"

namespace ndtslam {

class Interrupted : public Error {
public:
    explicit Interrupted(const std::string& hint = "")
        : Error("interrupted", hint.empty() ? "stopped on request; nothing of the step in progress was written"
                                            : hint) {}
};

// Async-signal-safe: sets the flag.
void requestStop();
bool stopRequested();
// Forgets a stop request (to work on after handling Interrupted).
void clearStopRequest();
// Throws Interrupted once a stop was requested.
void throwIfStopRequested();
// SIGINT and SIGTERM request a stop (a second one ends the program at once); SIGXFSZ is
// ignored, so that a write past the file size limit fails as a full disk does instead of
// killing the program.
void installStopHandlers();

}  // namespace ndtslam
