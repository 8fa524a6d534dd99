// Fuzzes the trajectory readers (TUM and Redwood .log). A trajectory that
// reads must write and read back to the same number of poses.
#include <cstddef>
#include <cstdint>

#include "libbundle/io/trajectory_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using bundle::fuzz::Require;
  for (const char* name : {"trajectory.txt", "trajectory.log"}) {
    const std::string path = bundle::fuzz::WriteInput(name, data, size);
    bundle::StatusOr<bundle::Trajectory> read = bundle::ReadTrajectory(path);
    if (!read.ok()) {
      Require(!read.status().message().empty());
      continue;
    }
    const std::string copy = bundle::fuzz::ScratchDir() + "/copy.txt";
    if (!bundle::WriteTumTrajectory(copy, *read).ok()) continue;
    bundle::StatusOr<bundle::Trajectory> again =
        bundle::ReadTumTrajectory(copy);
    Require(again.ok() && again->size() == read->size());
  }
  return 0;
}
