// `ndtslam view RUN_DIR [--eval EVAL_DIR] --out view.html`: the run in 3D, one HTML file.
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"
#include "ndtslam/io/files.hpp"
#include "ndtslam/report/viewer.hpp"
#include "steps.hpp"

namespace ndtslam::app {

namespace {

struct ViewOptions {
    std::string run, eval, out;
    std::size_t max_points = 2000000;
};

int runView(const ViewOptions& o) {
    if (o.out.empty()) throw Error("--out", "is required (the .html to write)");
    const std::string three = report::findThreeDir(selfPath());
    if (three.empty())
        throw Error("view", "three.js is not there (fetched when the build is configured with network access; "
                            "or set NDTSLAM_THREE_DIR)");
    const report::ViewerData data =
        report::loadViewerData(o.run, o.eval.empty() ? std::nullopt : std::optional<std::string>(o.eval), o.max_points);
    const std::string html = report::viewerHtml(data, three, std::filesystem::path(o.run).filename().string());
    io::writeFileAtomically(o.out, html);
    return 0;
}

}  // namespace

Action addViewCommand(CLI::App& app) {
    auto o = std::make_shared<ViewOptions>();
    CLI::App* sub = app.add_subcommand("view", "A run's map, trajectory, loops and radius in 3D (one HTML file)");
    sub->add_option("RUN_DIR", o->run, "output folder of ndtslam run")->required();
    sub->add_option("--eval", o->eval, "output folder of ndtslam eval on that run: colour by 3D error, ground truth");
    sub->add_option("--out", o->out, "the .html to write (self-contained: no server, no network)");
    sub->add_option("--max-points", o->max_points, "map points shown at most (every k-th beyond)")->capture_default_str();
    return [o] { return runView(*o); };
}

}  // namespace ndtslam::app
