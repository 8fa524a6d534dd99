// Fuzzes the ScanNet .sens reader: open (header and frame index) and decode
// the first frames. A frame that reads has BGR colour and float depth of the
// camera's size.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "libbundle/io/sequence.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using bundle::fuzz::Require;
  const std::string path = bundle::fuzz::WriteInput("input.sens", data, size);
  bundle::SequenceOptions options;
  options.format = "sens";
  bundle::StatusOr<std::unique_ptr<bundle::SequenceReader>> sequence =
      bundle::OpenSequence(path, options);
  if (!sequence.ok()) {
    Require(!sequence.status().message().empty());
    return 0;
  }
  const bundle::SequenceReader& reader = **sequence;
  Require(reader.NumFrames() > 0);
  for (int i = 0; i < std::min(reader.NumFrames(), 3); ++i) {
    bundle::StatusOr<bundle::RgbdFrame> frame = reader.ReadFrame(i);
    if (!frame.ok()) continue;
    Require(frame->color.type() == CV_8UC3 && frame->depth.type() == CV_32FC1);
    Require(frame->color.cols == reader.info().camera.width &&
            frame->color.rows == reader.info().camera.height);
    Require(frame->depth.size() == frame->color.size());
  }
  return 0;
}
