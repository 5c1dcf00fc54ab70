#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ndtslam::app {

// Each subcommand registers its options and returns the action to run when it was chosen.
using Action = std::function<int()>;
Action addRegisterCommand(CLI::App& app);
Action addEvalCommand(CLI::App& app);
Action addRunCommand(CLI::App& app);
Action addSkyplotCommand(CLI::App& app);
Action addInfoCommand(CLI::App& app);
Action addSimulateCommand(CLI::App& app);
Action addDemoCommand(CLI::App& app);
Action addCalibrateCommand(CLI::App& app);
Action addBatchCommand(CLI::App& app);
Action addRealismCommand(CLI::App& app);
Action addViewCommand(CLI::App& app);

// Every subcommand on `app` (with the version flag), each name with its action.
std::vector<std::pair<std::string, Action>> addCommands(CLI::App& app);
// Runs the subcommand `app` parsed: its exit code, and for a failure the one line that names
// the file or option and the problem in `error` (2: bad input, 1: internal error).
int runChosen(const CLI::App& app, const std::vector<std::pair<std::string, Action>>& commands,
              std::string& error);
// `ndtslam ARGS` in this process, as the demo's and batch's steps run: what main would return,
// and its error line. Safe on several threads at once.
int runInProcess(const std::vector<std::string>& args, std::string& error);

// Parses "a,b,c" into numbers; throws ndtslam::Error naming `option` on a bad value.
std::vector<double> parseNumberList(const std::string& option, const std::string& text);
// The same, requiring exactly n numbers.
std::vector<double> parseNumberList(const std::string& option, const std::string& text, std::size_t n);

}  // namespace ndtslam::app
