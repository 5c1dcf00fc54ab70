// The offline pipeline over a scan source: the next scan is read and prepared on a second
// thread while the current one is matched (the same result as in order).
#include <algorithm>
#include <chrono>
#include <future>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"
#include "ndtslam/pipeline/pipeline.hpp"

namespace ndtslam::pipeline {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Loaded {
    PointCloud scan;
    PreparedScan prepared;
    bool has_prepared = false;
    double load_ms = 0.0;
};

Loaded load(const io::ScanSequence& seq, std::size_t i) {
    Loaded l;
    const auto t0 = std::chrono::steady_clock::now();
    l.scan = seq.load(i);
    l.load_ms = msSince(t0);
    return l;
}

Loaded fetch(const io::ScanSequence& seq, const Pipeline& pipeline, std::size_t i) {
    Loaded l = load(seq, i);
    l.prepared = pipeline.prepare(l.scan);
    l.has_prepared = true;
    return l;
}

}  // namespace

Result run(const Options& options, const io::ScanSequence& scans, const Hooks& hooks) {
    const std::size_t first = options.first, last = std::min(options.last, scans.size());
    if (first >= last) throw Error("scans", "the selection holds no scans");
    Pipeline pipeline(options, hooks);
    const std::launch policy =
        options.slam.odometry.ndt.num_threads > 1 ? std::launch::async : std::launch::deferred;
    auto ahead = [&](std::size_t i) {
        return std::async(policy, fetch, std::cref(scans), std::cref(pipeline), i);
    };
    double load_ms = 0.0;
    const auto t_loop = std::chrono::steady_clock::now();
    // The first scan starts the pipeline (the sensor preset is chosen from it); reading ahead
    // begins once it has.
    std::future<Loaded> next;
    for (std::size_t i = first; i < last; ++i) {
        throwIfStopRequested();
        Loaded cur = i == first ? load(scans, i) : next.get();
        if (pipeline.started() && i + 1 < last) next = ahead(i + 1);
        try {
            pipeline.add(scans.time(i), cur.scan, cur.has_prepared ? &cur.prepared : nullptr,
                         scans.kitti_layout);
        } catch (const Error& e) {
            throw Error(scans.name(i), e.problem());
        }
        if (i == first && i + 1 < last) next = ahead(i + 1);
        load_ms += cur.load_ms;
        if (hooks.progress) hooks.progress(i - first + 1, last - first);
    }
    const double loop_s = msSince(t_loop) / 1000.0;
    Result r = pipeline.finish();
    r.stats.load_ms = load_ms;
    r.stats.loop_s = loop_s;
    return r;
}

}  // namespace ndtslam::pipeline
