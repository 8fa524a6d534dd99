// The bundlekit subcommands. Each lives in apps/<name>_command.cc and adds
// itself to the CLI11 app; its callback stores the process exit code
// (0 ok, 1 run failed, 2 bad usage or config) in *exit_code.
#ifndef APPS_COMMANDS_H_
#define APPS_COMMANDS_H_

#include <string>

#include <CLI/CLI.hpp>

#include "libbundle/util/status.h"

namespace bundle {

void AddVersionCommand(CLI::App* app, int* exit_code);
void AddHelpCommand(CLI::App* app, int* exit_code);
void AddReconstructCommand(CLI::App* app, int* exit_code);
void AddPlanCommand(CLI::App* app, int* exit_code);
void AddInfoCommand(CLI::App* app, int* exit_code);
void AddEvalCommand(CLI::App* app, int* exit_code);
void AddSynthCommand(CLI::App* app, int* exit_code);
void AddNistCommand(CLI::App* app, int* exit_code);
void AddTrackCommand(CLI::App* app, int* exit_code);
void AddMatchCommand(CLI::App* app, int* exit_code);
void AddSolveCommand(CLI::App* app, int* exit_code);
void AddCompareCommand(CLI::App* app, int* exit_code);

// Prints "bundlekit <command>: <status message>" to stderr and returns the
// exit code for it.
int ReportStatus(const std::string& command, const Status& status);

}  // namespace bundle

#endif  // APPS_COMMANDS_H_
