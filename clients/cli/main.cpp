// gridscan: the command-line client.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "clients/cli/commands.h"
#include "pipeline/core/error.h"

int main(int argc, char** argv) {
  CLI::App app{"gridscan: areal 3D scanner tools"};
  app.require_subcommand(1);
  gridscan::cli::addCalibrateCommand(app);
  gridscan::cli::addDecodeCommand(app);
  gridscan::cli::addDevicesCommand(app);
  gridscan::cli::addFileCommands(app);
  gridscan::cli::addProcessCommand(app);
  gridscan::cli::addStatusCommand(app);
  gridscan::cli::addScanCommand(app);
  gridscan::cli::addPullCommand(app);
  gridscan::cli::addWatchCommand(app);
#ifdef GRIDSCAN_WITH_SIMULATOR
  gridscan::cli::addDemoCommand(app);
  gridscan::cli::addSimCommand(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const gridscan::Error& e) {
    std::fprintf(stderr, "gridscan: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gridscan: unexpected failure: %s\n", e.what());
    return 1;
  }
  return 0;
}
