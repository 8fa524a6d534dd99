#include <climits>
#include <filesystem>
#include <iostream>

#include <ceres/version.h>
#include <Eigen/Core>
#include <opencv2/core/version.hpp>

#include "apps/commands.h"
#include "libbundle/io/camera_presets.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"

#ifndef BUNDLE_VERSION
#define BUNDLE_VERSION "unknown"
#endif

namespace bundle {

int ReportStatus(const std::string& command, const Status& status) {
  if (!status.ok()) {
    std::cerr << "bundlekit " << command << ": " << status.ToString() << "\n";
  }
  return ExitCodeFor(status);
}

CLI::Option* AddThreadsOption(CLI::App* command, int* threads,
                              const std::string& description) {
  const CLI::Validator range(
      [](std::string& text) -> std::string {
        long long value = 0;
        std::string error;
        if (!ParseInt(text, &value) || value < INT_MIN || value > INT_MAX) {
          return "--threads = " + text +
                 "; must be an integer: 0 (all) or 1.." +
                 std::to_string(MaxNumThreads());
        }
        if (!ValidateNumThreads("--threads", static_cast<int>(value), &error)) {
          return error;
        }
        return "";
      },
      "0 (all) or 1.." + std::to_string(MaxNumThreads()));
  return command->add_option("--threads", *threads, description)
      ->check(range)
      ->capture_default_str();
}

CLI::Option* AddFrameCountOption(CLI::App* command, const std::string& name,
                                 int* frames, const std::string& description) {
  const CLI::Validator non_negative(
      [name](std::string& text) -> std::string {
        long long value = 0;
        if (!ParseInt(text, &value) || value < 0 || value > INT_MAX) {
          return name + " = " + text + "; must be an integer >= 0 (0 = all)";
        }
        return "";
      },
      "N >= 0");
  return command->add_option(name, *frames, description)->check(non_negative);
}

CLI::Validator ReadableFile() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        const Status readable = CheckReadableFile(path);
        return readable.ok() ? "" : readable.message();
      },
      "FILE");
}

CLI::Validator ReadableCameraFile() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (!IsCameraPath(value)) return "";
        const Status readable = CheckReadableFile(value);
        return readable.ok() ? "" : readable.message();
      },
      "PRESET|FILE");
}

CLI::Validator OutputFolder() {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        if (path.empty()) return "must name a folder, got ''";
        std::error_code ec;
        if (std::filesystem::exists(path, ec) &&
            !std::filesystem::is_directory(path, ec)) {
          return "'" + path + "' exists and is not a folder";
        }
        return "";
      },
      "DIR");
}

NewFolders::NewFolders(std::vector<std::string> paths) {
  for (std::string& path : paths) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) new_paths_.push_back(path);
  }
}

void NewFolders::Remove() const {
  for (auto it = new_paths_.rbegin(); it != new_paths_.rend(); ++it) {
    std::error_code ec;
    if (std::filesystem::is_directory(*it, ec) &&
        std::filesystem::is_empty(*it, ec)) {
      std::filesystem::remove(*it, ec);
    }
  }
}

void AddVersionCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand("version", "Print version and libraries");
  sub->callback([exit_code] {
    std::cout << "bundlekit " << BUNDLE_VERSION << "\n"
              << "  Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION
              << "." << EIGEN_MINOR_VERSION << "\n"
              << "  Ceres " << CERES_VERSION_STRING << "\n"
              << "  OpenCV " << CV_VERSION << "\n";
    *exit_code = 0;
  });
}

void AddHelpCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand("help", "List commands, or help on one");
  auto command = std::make_shared<std::string>();
  sub->add_option("command", *command, "Command to describe");
  sub->callback([app, command, exit_code] {
    if (command->empty()) {
      // Not app->help(): CLI11 delegates that to the selected subcommand,
      // which here is `help` itself.
      std::cout << app->get_formatter()->make_help(app, app->get_name(),
                                                   CLI::AppFormatMode::Normal);
      *exit_code = 0;
      return;
    }
    try {
      std::cout << app->get_subcommand(*command)->help();
      *exit_code = 0;
    } catch (const CLI::OptionNotFound&) {
      std::cerr << "bundlekit help: unknown command '" << *command
                << "'; run 'bundlekit help' for the list\n";
      *exit_code = 2;
    }
  });
}

}  // namespace bundle
