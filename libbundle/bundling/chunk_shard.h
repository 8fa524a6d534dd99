// Shard files: the ChunkResults of a range of chunks, as `bundlekit
// reconstruct --chunks A:B` writes them (SHARD/chunks.bin) and
// `--from-shards` reads them back.
//
// Format (little-endian): magic "BNDLCHNK", uint32 format version, uint64
// payload size, uint32 CRC-32 of the payload, the payload, "END.". The
// payload: the fingerprint (string: sequence listing + effective config, as
// the caller computes it), uint32 total chunks of the sequence, uint32
// first chunk, uint32 chunk count, then each ChunkResult (summary with its
// solver summaries, local poses, remaining correspondences, keyframe with
// keypoints, descriptors and dense cache, per-frame notes, the dense caches
// of the frames the chunk owns). Doubles and floats are stored bit for bit,
// so a run from shards is byte-identical to the one-process run.
#ifndef LIBBUNDLE_BUNDLING_CHUNK_SHARD_H_
#define LIBBUNDLE_BUNDLING_CHUNK_SHARD_H_

#include <string>
#include <vector>

#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/util/status.h"

namespace bundle {

constexpr uint32_t kChunkShardVersion = 1;

struct ChunkShard {
  std::string fingerprint;
  int total_chunks = 0;  // PlanChunks of the whole sequence
  int first_chunk = 0;   // chunks [first_chunk, first_chunk + chunks.size())
  std::vector<ChunkResult> chunks;
};

std::string SerializeChunkShard(const ChunkShard& shard);

// DataError naming `source`, the byte offset and the field for a truncated,
// corrupt (checksum), foreign (magic) or newer-version file.
StatusOr<ChunkShard> DeserializeChunkShard(const std::string& bytes,
                                           const std::string& source);

// Atomic write / read of a shard file.
Status WriteChunkShard(const std::string& path, const ChunkShard& shard);
StatusOr<ChunkShard> ReadChunkShard(const std::string& path);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_CHUNK_SHARD_H_
