// Fuzzes the PLY reader. A mesh that reads has in-range face indices and one
// normal / colour per vertex when it has any.
#include <cstddef>
#include <cstdint>

#include "libbundle/io/ply.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using bundle::fuzz::Require;
  const std::string path = bundle::fuzz::WriteInput("mesh.ply", data, size);
  bundle::StatusOr<bundle::TriangleMesh> mesh = bundle::ReadPly(path);
  if (!mesh.ok()) {
    Require(!mesh.status().message().empty());
    return 0;
  }
  const size_t n = mesh->vertices.size();
  Require(mesh->normals.empty() || mesh->normals.size() == n);
  Require(mesh->colors.empty() || mesh->colors.size() == n);
  for (const auto& face : mesh->faces) {
    for (int k = 0; k < 3; ++k) {
      Require(face[k] >= 0 && static_cast<size_t>(face[k]) < n);
    }
  }
  return 0;
}
