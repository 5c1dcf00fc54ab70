#pragma once
#include <CLI/CLI.hpp>
#include <functional>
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

// Parses "a,b,c" into numbers; throws ndtslam::Error naming `option` on a bad value.
std::vector<double> parseNumberList(const std::string& option, const std::string& text);
// The same, requiring exactly n numbers.
std::vector<double> parseNumberList(const std::string& option, const std::string& text, std::size_t n);

}  // namespace ndtslam::app
