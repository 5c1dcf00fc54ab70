#pragma once
#include <chrono>
#include <cstddef>

namespace ndtslam::app {

// One self-overwriting line on stderr (scans done, scans/s, ETA), only when stderr is a
// terminal and not --quiet.
class Progress {
public:
    Progress(std::size_t total, bool quiet);
    void update(std::size_t done);
    void finish();

private:
    std::size_t total_;
    bool enabled_;
    std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace ndtslam::app
