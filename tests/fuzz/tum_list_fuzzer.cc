// Fuzzes the TUM list parsing behind OpenSequence: the input is rgb.txt and
// depth.txt of one folder (paired both ways, nearest and associate.py) and
// the associations file of another. An opened sequence has frames with
// strictly increasing timestamps.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "libbundle/io/sequence.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

void CheckOpened(const std::string& folder, const std::string& mode) {
  bundle::SequenceOptions options;
  options.format = "tum";
  options.camera = "primesense_default";
  options.association_mode = mode;
  bundle::StatusOr<std::unique_ptr<bundle::SequenceReader>> sequence =
      bundle::OpenSequence(folder, options);
  if (!sequence.ok()) {
    bundle::fuzz::Require(!sequence.status().message().empty());
    return;
  }
  const bundle::SequenceReader& reader = **sequence;
  bundle::fuzz::Require(reader.NumFrames() > 0);
  for (int i = 1; i < reader.NumFrames(); ++i) {
    bundle::fuzz::Require(reader.Frame(i).timestamp >
                          reader.Frame(i - 1).timestamp);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string lists = bundle::fuzz::ScratchDir() + "/lists";
  const std::string assoc = bundle::fuzz::ScratchDir() + "/assoc";
  std::filesystem::create_directories(lists);
  std::filesystem::create_directories(assoc);
  bundle::fuzz::WriteInput("lists/rgb.txt", data, size);
  bundle::fuzz::WriteInput("lists/depth.txt", data, size);
  bundle::fuzz::WriteInput("assoc/associations.txt", data, size);
  CheckOpened(lists, "nearest");
  CheckOpened(lists, "associate_py");
  CheckOpened(assoc, "nearest");
  return 0;
}
