// Sharded reconstruction (`reconstruct --chunks A:B`, `--from-shards`,
// `bundlekit plan`): chunk ranges, the fingerprint that ties a shard to its
// sequence and effective config, and the checks that the shards of a run
// cover every chunk exactly once.
#ifndef APPS_SHARDS_H_
#define APPS_SHARDS_H_

#include <string>
#include <utility>
#include <vector>

#include "libbundle/bundling/chunk_shard.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/status.h"

namespace bundle {

// "A:B" (chunks A <= c < B) within [0, num_chunks); InvalidArgument naming
// --chunks and the allowed range otherwise.
StatusOr<std::pair<int, int>> ParseChunkRange(const std::string& text,
                                              int num_chunks);

// Identifies what a shard was computed from: the sequence's format, camera,
// depth scale and frame listing (timestamps and file names, not folders, so
// a dataset mounted elsewhere matches) over its first num_frames frames,
// and the effective config (Config::ToYaml).
std::string ShardFingerprint(const SequenceReader& reader, int num_frames,
                             const std::string& config_yaml);

// The shard ranges of `num_chunks` chunks: `num_shards` shards as equal as
// possible, or chunks_per_shard chunks each (exactly one of the two > 0).
std::vector<std::pair<int, int>> PlanShards(int num_chunks, int num_shards,
                                            int chunks_per_shard);

// Writes SHARD/chunks.bin (ChunkShard) and SHARD/shard.json (what it holds:
// sequence, chunk and frame range, fingerprint, per-chunk solution),
// both atomically.
Status WriteShardFolder(const std::string& folder, const std::string& sequence,
                        const ChunkShard& shard);

// Reads the shards (each a folder holding chunks.bin, or the file itself)
// and returns the chunk results of all of them in chunk order.
// InvalidArgument naming the shard when one is unreadable or corrupt, comes
// from another sequence or config (fingerprint), overlaps another or when
// chunks are missing.
StatusOr<std::vector<ChunkResult>> ReadShards(
    const std::vector<std::string>& shards, const std::string& fingerprint,
    int num_chunks);

}  // namespace bundle

#endif  // APPS_SHARDS_H_
