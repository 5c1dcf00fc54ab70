#include "commands.hpp"

#include <new>

#include "ndtslam/core/error.hpp"
#include "ndtslam/core/interrupt.hpp"

namespace ndtslam::app {

std::vector<std::pair<std::string, Action>> addCommands(CLI::App& app) {
    app.require_subcommand(1);
    app.set_version_flag("--version", "ndtslam 0.1.0");
    return {{"register", addRegisterCommand(app)}, {"eval", addEvalCommand(app)},
            {"run", addRunCommand(app)},           {"skyplot", addSkyplotCommand(app)},
            {"info", addInfoCommand(app)},         {"simulate", addSimulateCommand(app)},
            {"demo", addDemoCommand(app)},         {"calibrate", addCalibrateCommand(app)},
            {"batch", addBatchCommand(app)},       {"realism", addRealismCommand(app)},
            {"view", addViewCommand(app)}};
}

int runChosen(const CLI::App& app, const std::vector<std::pair<std::string, Action>>& commands,
              std::string& error) {
    try {
        for (const auto& [name, action] : commands)
            if (app.got_subcommand(name)) return action();
    } catch (const Interrupted& e) {
        error = e.what();
        return 130;
    } catch (const Error& e) {
        error = e.what();
        return 2;
    } catch (const std::bad_alloc&) {
        error = "out of memory (an input declares more data than fits?)";
        return 2;
    } catch (const std::exception& e) {
        error = std::string("internal error: ") + e.what();
        return 1;
    }
    error = "no command";
    return 2;
}

int runInProcess(const std::vector<std::string>& args, std::string& error) {
    CLI::App app{"ndtslam"};
    const auto commands = addCommands(app);
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
    try {
        app.parse(reversed);
    } catch (const CLI::ParseError& e) {
        error = e.what();
        return 2;
    }
    return runChosen(app, commands, error);
}

}  // namespace ndtslam::app
