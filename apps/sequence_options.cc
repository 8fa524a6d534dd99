#include "apps/sequence_options.h"

#include <string>
#include <vector>

#include "apps/commands.h"
#include "libbundle/io/camera_presets.h"

namespace bundle {

void AddSequenceOptions(CLI::App* command, SequenceOptions* options) {
  std::vector<std::string> formats = {"auto"};
  for (const std::string& name : SequenceFormatNames()) formats.push_back(name);
  std::string presets;
  for (const std::string& name : CameraPresetNames()) {
    presets += (presets.empty() ? "" : ", ") + name;
  }
  command
      ->add_option("--format", options->format,
                   "Sequence format (default: detected from the path)")
      ->check(CLI::IsMember(formats))
      ->default_str("auto");
  command->add_option("--camera", options->camera,
                      "Camera preset (" + presets +
                          ") or camera YAML file (default: what the data "
                          "says, else primesense_default)");
  command
      ->add_option("--depth-scale", options->depth_scale,
                   "Raw depth units per metre (default: the format's own)")
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--groundtruth", options->groundtruth,
                   "Ground-truth trajectory (TUM or .log) replacing the "
                   "sequence's own")
      ->check(ReadableFile());
  command
      ->add_option("--associations", options->associations,
                   "TUM/ICL associations file to pair frames with")
      ->check(ReadableFile());
  command
      ->add_option("--association", options->association_mode,
                   "Pairing of rgb.txt and depth.txt: nearest (every colour "
                   "image keeps its nearest depth image) or associate_py "
                   "(one-to-one, exactly as TUM's associate.py)")
      ->check(CLI::IsMember({"nearest", "associate_py"}))
      ->default_str(options->association_mode);
}

}  // namespace bundle
