// Fuzzes the shard reader (libbundle/bundling/chunk_shard.h). The input is
// read twice: as a whole file, and as a payload wrapped in a valid header
// with its CRC-32 (a mutated payload would otherwise never get past the
// checksum). A shard that reads is consistent: it serialises back to the
// bytes it was read from.
#include <cstddef>
#include <cstdint>
#include <string>

#include "libbundle/bundling/chunk_shard.h"
#include "libbundle/util/byte_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using bundle::fuzz::Require;
  const std::string input(reinterpret_cast<const char*>(data), size);
  bundle::StatusOr<bundle::ChunkShard> whole =
      bundle::DeserializeChunkShard(input, "input");
  Require(whole.ok() || !whole.status().message().empty());

  bundle::ByteWriter w;
  w.Bytes("BNDLCHNK", 8);
  w.Le<uint32_t>(bundle::kChunkShardVersion);
  w.Le<uint64_t>(input.size());
  w.Le<uint32_t>(bundle::Crc32(input.data(), input.size()));
  w.Bytes(input.data(), input.size());
  w.Bytes("END.", 4);
  const std::string wrapped = w.Take();
  bundle::StatusOr<bundle::ChunkShard> shard =
      bundle::DeserializeChunkShard(wrapped, "payload");
  if (!shard.ok()) {
    Require(!shard.status().message().empty());
    return 0;
  }
  Require(bundle::SerializeChunkShard(*shard) == wrapped);
  return 0;
}
