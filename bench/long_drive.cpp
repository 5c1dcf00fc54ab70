// bench/long_drive SIM_FOLDER OUT.csv [--threads N]: a long simulated drive (written with
// `simulate --no-scans`, its scans cast again as they are read) through default mode with
// loop closure, as `ndtslam run` does it. Every 100 scans it records the time per scan of
// those 100 (reading and casting included) and the resident memory; at the end it prints the
// peak memory and the mean time per scan of the last ten minutes of the drive against the
// first ten, the ratio the drive must keep below 1.3 with memory below 2 GiB.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "ndtslam/pipeline/pipeline.hpp"
#include "ndtslam/sim/simulate.hpp"

using namespace ndtslam;

namespace {

double residentMb() {
    long pages = 0, resident = 0;
    std::ifstream("/proc/self/statm") >> pages >> resident;
    return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peakMb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

struct Sample {
    std::size_t scans = 0;
    double drive_s = 0.0, ms_per_scan = 0.0, rss_mb = 0.0;
};

double meanMs(const std::vector<Sample>& samples, double from_s, double to_s) {
    double sum = 0.0;
    int n = 0;
    for (const Sample& s : samples)
        if (s.drive_s >= from_s && s.drive_s < to_s) sum += s.ms_per_scan, ++n;
    return n ? sum / n : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: long_drive SIM_FOLDER OUT.csv [--threads N]\n");
        return 2;
    }
    const auto scans = sim::openReplay(argv[1]);
    pipeline::Options o;
    o.slam.odometry.ndt.num_threads = argc > 4 && std::string(argv[3]) == "--threads" ? std::stoi(argv[4]) : 2;
    std::vector<Sample> samples;
    auto last = std::chrono::steady_clock::now();
    pipeline::Hooks hooks;
    hooks.progress = [&](std::size_t done, std::size_t total) {
        if (done % 100 != 0 && done != total) return;
        const auto now = std::chrono::steady_clock::now();
        const std::size_t since = done - (samples.empty() ? 0 : samples.back().scans);
        samples.push_back({done, scans->time(done - 1) - scans->time(0),
                           std::chrono::duration<double, std::milli>(now - last).count() / double(since), residentMb()});
        last = now;
        if (isatty(2))
            std::fprintf(stderr, "\r%zu / %zu scans, %.1f ms/scan, %.0f MB   ", done, total,
                         samples.back().ms_per_scan, samples.back().rss_mb);
    };
    const pipeline::Result r = pipeline::run(o, *scans, hooks);
    std::ofstream csv(argv[2]);
    csv << "scans,drive_s,ms_per_scan,rss_mb\n";
    for (const Sample& s : samples) csv << s.scans << ',' << s.drive_s << ',' << s.ms_per_scan << ',' << s.rss_mb << '\n';
    const double end = samples.back().drive_s;
    const double first = meanMs(samples, 0.0, 600.0), final = meanMs(samples, end - 600.0, end + 1.0);
    std::printf("%zu scans, %.0f s of driving, %zu keyframes, %zu loops closed\n", r.optimized.size(), end,
                r.stats.keyframes, r.stats.loops_accepted);
    std::printf("ms per scan: first 10 min %.2f, last 10 min %.2f, ratio %.3f (target < 1.3)\n", first, final,
                final / first);
    std::printf("peak resident memory %.0f MB (target < 2048)\n", peakMb());
    return 0;
}
