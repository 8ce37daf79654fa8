// The `gridscan` subcommands. Each registers itself on the app; main() runs the one chosen.
#pragma once

#include <CLI/CLI.hpp>

namespace gridscan::cli {

void addCalibrateCommand(CLI::App& app);
// `calibrate capture`, on the calibrate subcommand (calibrate_capture.cpp).
void addCalibrateCaptureCommand(CLI::App& calibrate);
void addDecodeCommand(CLI::App& app);
void addDevicesCommand(CLI::App& app);
// process: the merge of a scan's patches into one mesh.
void addProcessCommand(CLI::App& app);
// info and export, on .gsp files.
void addFileCommands(CLI::App& app);
// gridscand's client commands.
void addStatusCommand(CLI::App& app);
void addScanCommand(CLI::App& app);
void addPullCommand(CLI::App& app);
void addWatchCommand(CLI::App& app);
// Built with GRIDSCAN_WITH_SIMULATOR only.
void addDemoCommand(CLI::App& app);
void addSimCommand(CLI::App& app);

}  // namespace gridscan::cli
