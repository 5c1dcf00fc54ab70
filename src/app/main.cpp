// The `ndtslam` command line. Every failure is one line on stderr and exit code 2.
#include <iostream>
#include <new>

#include "commands.hpp"
#include "ndtslam/core/error.hpp"

int main(int argc, char** argv) {
    CLI::App app{"ndtslam: NDT-based LiDAR graph SLAM toolkit"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "ndtslam 0.1.0");
    ndtslam::app::Action reg = ndtslam::app::addRegisterCommand(app);
    ndtslam::app::Action ev = ndtslam::app::addEvalCommand(app);
    ndtslam::app::Action run = ndtslam::app::addRunCommand(app);
    ndtslam::app::Action sky = ndtslam::app::addSkyplotCommand(app);
    ndtslam::app::Action info = ndtslam::app::addInfoCommand(app);
    ndtslam::app::Action simulate = ndtslam::app::addSimulateCommand(app);
    ndtslam::app::Action demo = ndtslam::app::addDemoCommand(app);
    ndtslam::app::Action calibrate = ndtslam::app::addCalibrateCommand(app);
    ndtslam::app::Action batch = ndtslam::app::addBatchCommand(app);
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
    try {
        if (app.got_subcommand("register")) return reg();
        if (app.got_subcommand("eval")) return ev();
        if (app.got_subcommand("run")) return run();
        if (app.got_subcommand("skyplot")) return sky();
        if (app.got_subcommand("info")) return info();
        if (app.got_subcommand("simulate")) return simulate();
        if (app.got_subcommand("demo")) return demo();
        if (app.got_subcommand("calibrate")) return calibrate();
        if (app.got_subcommand("batch")) return batch();
    } catch (const ndtslam::Error& e) {
        std::cerr << "ndtslam: " << e.what() << "\n";
        return 2;
    } catch (const std::bad_alloc&) {
        std::cerr << "ndtslam: out of memory (an input declares more data than fits?)\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "ndtslam: internal error: " << e.what() << "\n";
        return 1;
    }
    return 2;
}
