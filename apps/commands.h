// The bundlekit subcommands. Each lives in apps/<name>_command.cc and adds
// itself to the CLI11 app; its callback stores the process exit code
// (0 ok, 1 run failed, 2 bad usage or config) in *exit_code.
#ifndef APPS_COMMANDS_H_
#define APPS_COMMANDS_H_

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "libbundle/io/invalid_frame.h"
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
void AddConfigCommand(CLI::App* app, int* exit_code);

// Adds `--threads` to a command: 0 (all) or 1..MaxNumThreads()
// (parallel_for.h); anything else is a usage error (exit 2) naming --threads.
CLI::Option* AddThreadsOption(CLI::App* command, int* threads,
                              const std::string& description);

// Adds a frame-count option such as `--frames N` (0 = all); a negative or
// non-integer N is a usage error (exit 2) naming the option.
CLI::Option* AddFrameCountOption(CLI::App* command, const std::string& name,
                                 int* frames, const std::string& description);

// CLI11 checks for options that name an input file (--config,
// --groundtruth, eval --gt ...): the value must name a readable file, not a
// folder (CheckReadableFile), else it is a usage error (exit 2) such as
// "--groundtruth: 'X' is a directory". ReadableCameraFile checks --camera
// only when it is a path (IsCameraPath), not a preset name; it is for
// commands without a sequence (synth): with one, OpenSequence checks the
// sequence first and reports a bad camera as InvalidArgument itself.
CLI::Validator ReadableFile();
CLI::Validator ReadableCameraFile();
// For --out FOLDER: not empty, and not an existing non-folder (exit 2).
CLI::Validator OutputFolder();

// Folders a command is about to create: Remove() deletes those of them that
// did not exist at construction and are empty now, deepest first, so that a
// run that failed (a full disk) leaves no empty folders behind.
class NewFolders {
 public:
  explicit NewFolders(std::vector<std::string> paths);
  void Remove() const;

 private:
  std::vector<std::string> new_paths_;
};

// Prints "bundlekit <command>: <status message>" to stderr and returns the
// exit code for it.
int ReportStatus(const std::string& command, const Status& status);

// InvalidFrameLine: libbundle/io/invalid_frame.h.

}  // namespace bundle

#endif  // APPS_COMMANDS_H_
