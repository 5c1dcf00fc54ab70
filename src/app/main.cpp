// The `ndtslam` command line. Every failure is one line on stderr and exit code 2; a stop
// asked for by SIGINT or SIGTERM is one line and exit code 130.
#include <iostream>

#include "commands.hpp"
#include "ndtslam/core/interrupt.hpp"

int main(int argc, char** argv) {
    ndtslam::installStopHandlers();
    CLI::App app{"ndtslam: NDT-based LiDAR graph SLAM toolkit"};
    const auto commands = ndtslam::app::addCommands(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "ndtslam: " << e.what() << " (see --help)\n";
        return 2;
    }
    std::string error;
    const int code = ndtslam::app::runChosen(app, commands, error);
    if (!error.empty()) std::cerr << "ndtslam: " << error << "\n";
    return code;
}
