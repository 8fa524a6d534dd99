#include "apps/shards.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include <nlohmann/json.hpp>

#include "libbundle/util/byte_io.h"
#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

std::string BaseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Hex(uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof(text), "%08x", value);
  return text;
}

std::string Exact(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

bool IsDirectory(const std::string& path) {
  struct stat s;
  return ::stat(path.c_str(), &s) == 0 && S_ISDIR(s.st_mode);
}

}  // namespace

StatusOr<std::pair<int, int>> ParseChunkRange(const std::string& text,
                                              int num_chunks) {
  const std::string allowed =
      "; the sequence has " + std::to_string(num_chunks) +
      " chunks: A:B with 0 <= A < B <= " + std::to_string(num_chunks);
  const size_t colon = text.find(':');
  int a = 0, b = 0;
  size_t used_a = 0, used_b = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    a = std::stoi(text.substr(0, colon), &used_a);
    b = std::stoi(text.substr(colon + 1), &used_b);
  } catch (const std::exception&) {
    return InvalidArgument("--chunks '" + text + "' is not A:B" + allowed);
  }
  if (used_a != colon || used_b != text.size() - colon - 1 || a < 0 ||
      b > num_chunks || a >= b) {
    return InvalidArgument("--chunks " + text + " is not a chunk range" +
                           allowed);
  }
  return std::make_pair(a, b);
}

std::string ShardFingerprint(const SequenceReader& reader, int num_frames,
                             const std::string& config_yaml) {
  const SequenceInfo& info = reader.info();
  const CameraIntrinsics& c = info.camera;
  std::string listing;
  for (int i = 0; i < num_frames; ++i) {
    const FrameInfo& f = reader.Frame(i);
    listing += Exact(f.timestamp) + " " + Exact(f.depth_timestamp) + " " +
               BaseName(f.color_path) + " " + BaseName(f.depth_path) + "\n";
  }
  std::string camera;
  for (double v : {c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3}) {
    camera += " " + Exact(v);
  }
  return "format " + info.format + "; camera " + std::to_string(c.width) + "x" +
         std::to_string(c.height) + camera + "; depth scale " +
         Exact(info.depth_scale) + "; " + std::to_string(num_frames) +
         " frames, listing crc32 " +
         Hex(Crc32(listing.data(), listing.size())) + "; config crc32 " +
         Hex(Crc32(config_yaml.data(), config_yaml.size()));
}

std::vector<std::pair<int, int>> PlanShards(int num_chunks, int num_shards,
                                            int chunks_per_shard) {
  std::vector<std::pair<int, int>> shards;
  if (num_chunks <= 0) return shards;
  if (chunks_per_shard > 0) {
    for (int a = 0; a < num_chunks; a += chunks_per_shard) {
      shards.push_back({a, std::min(num_chunks, a + chunks_per_shard)});
    }
    return shards;
  }
  const int n = std::max(1, std::min(num_shards, num_chunks));
  for (int s = 0; s < n; ++s) {
    const int a = static_cast<int>(static_cast<int64_t>(num_chunks) * s / n);
    const int b =
        static_cast<int>(static_cast<int64_t>(num_chunks) * (s + 1) / n);
    shards.push_back({a, b});
  }
  return shards;
}

Status WriteShardFolder(const std::string& folder, const std::string& sequence,
                        const ChunkShard& shard) {
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(folder));
  BUNDLE_RETURN_IF_ERROR(
      WriteChunkShard(JoinPath(folder, "chunks.bin"), shard));
  nlohmann::ordered_json j;
  j["sequence"] = sequence;
  j["fingerprint"] = shard.fingerprint;
  j["format_version"] = kChunkShardVersion;
  j["total_chunks"] = shard.total_chunks;
  j["chunks"] = {shard.first_chunk,
                 shard.first_chunk + static_cast<int>(shard.chunks.size())};
  if (!shard.chunks.empty()) {
    j["frames"] = {
        shard.chunks.front().first_frame,
        shard.chunks.back().first_frame + shard.chunks.back().num_frames - 1};
  }
  nlohmann::ordered_json chunks = nlohmann::ordered_json::array();
  double seconds = 0.0;
  for (const ChunkResult& c : shard.chunks) {
    chunks.push_back({{"index", c.summary.index},
                      {"solution", c.summary.solution},
                      {"valid_frames", c.summary.num_valid_frames}});
    seconds +=
        c.times.frames_s + c.times.matching_s + c.times.chain_solve_verify_s;
  }
  j["chunk_results"] = chunks;
  j["seconds"] = seconds;
  return WriteFileAtomically(JoinPath(folder, "shard.json"), j.dump(2) + "\n");
}

StatusOr<std::vector<ChunkResult>> ReadShards(
    const std::vector<std::string>& shards, const std::string& fingerprint,
    int num_chunks) {
  std::vector<ChunkResult> chunks(num_chunks);
  std::vector<std::string> owner(num_chunks);
  for (const std::string& shard_path : shards) {
    const std::string file = IsDirectory(shard_path)
                                 ? JoinPath(shard_path, "chunks.bin")
                                 : shard_path;
    StatusOr<ChunkShard> shard = ReadChunkShard(file);
    if (!shard.ok()) {
      return InvalidArgument("--from-shards: " + shard.status().message());
    }
    if (shard->fingerprint != fingerprint) {
      return InvalidArgument(
          "--from-shards: " + file +
          " was made from another sequence or config:\n  shard: " +
          shard->fingerprint + "\n  this run: " + fingerprint);
    }
    if (shard->total_chunks != num_chunks) {
      return InvalidArgument(
          "--from-shards: " + file + " belongs to a plan of " +
          std::to_string(shard->total_chunks) + " chunks; this run has " +
          std::to_string(num_chunks));
    }
    for (ChunkResult& chunk : shard->chunks) {
      const int c = chunk.summary.index;
      if (!owner[c].empty()) {
        return InvalidArgument("--from-shards: chunk " + std::to_string(c) +
                               " is in both " + owner[c] + " and " + file);
      }
      owner[c] = file;
      chunks[c] = std::move(chunk);
    }
  }
  std::string missing;
  int num_missing = 0;
  for (int c = 0; c < num_chunks; ++c) {
    if (!owner[c].empty()) continue;
    if (++num_missing <= 10) missing += " " + std::to_string(c);
  }
  if (num_missing > 0) {
    return InvalidArgument(
        "--from-shards: " + std::to_string(num_missing) + " of " +
        std::to_string(num_chunks) + " chunks are in no shard:" + missing +
        (num_missing > 10 ? " ..." : "") +
        " (bundlekit plan lists the ranges; run the missing ones with "
        "--chunks A:B)");
  }
  return chunks;
}

}  // namespace bundle
