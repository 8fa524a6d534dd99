// Descriptor matching between two frames: exact brute force for SIFT (L2)
// and FLANN's LSH (or a linear scan) for ORB (Hamming), Lowe's ratio test, an
// optional mutual (cross) check, and at most `max_num_matches` matches kept by
// descriptor distance (BundleFusion keeps 128 raw matches per pair).
//
// Determinism:
//   - SIFT: exact brute force (the same neighbours as a linear scan; dot
//     products by one matrix product per block of queries, candidates
//     re-ranked by the summed distance), no randomness.
//   - ORB with `hamming_index = kLinear`: exact linear scan, deterministic.
//   - ORB with `hamming_index = kLsh`: approximate. Debian's FLANN 1.9.2
//     seeds its LSH hash tables from std::random_device (lsh_table.h), which
//     cannot be seeded from outside, so LSH matches may differ run to run.
//     Use kLinear where reproducibility matters (its cost at 1024 keys is a
//     few milliseconds).
// Ties are broken by keypoint index, and searches are single-threaded, so
// the result never depends on the thread count.
#ifndef LIBBUNDLE_FEATURES_FEATURE_MATCHER_H_
#define LIBBUNDLE_FEATURES_FEATURE_MATCHER_H_

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/frames/frame.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

enum class HammingIndex { kLsh, kLinear };

inline constexpr EnumName<HammingIndex> kHammingIndexNames[] = {
    {HammingIndex::kLsh, "lsh"}, {HammingIndex::kLinear, "linear"}};

const char* HammingIndexName(HammingIndex index);
bool ParseHammingIndex(const std::string& name, HammingIndex* index);

struct MatchingOptions {
  // Lowe's ratio: keep a match when best < ratio * second best distance.
  double ratio = 0.8;
  // Also require that the match is the best one in the other direction.
  bool mutual = false;
  // Matches kept per pair, smallest descriptor distance first.
  int max_num_matches = 128;
  // Index for binary (ORB) descriptors; see the header comment.
  HammingIndex hamming_index = HammingIndex::kLsh;
  // LSH parameters (FLANN's names): tables, key bits, multi-probe level.
  int lsh_table_number = 12;
  int lsh_key_size = 20;
  int lsh_multi_probe_level = 2;

  // The message names the key relative to this struct, e.g.
  // "ratio = 1.5; must be in (0, 1]" (matching.* in a config).
  bool Validate(std::string* error) const;
};

// A putative match between keypoint index_i of frame i and index_j of j.
struct FeatureMatch {
  int index_i = -1;
  int index_j = -1;
  // Descriptor distance: Euclidean for SIFT, Hamming bits for ORB.
  float distance = 0.0f;
};

// Matches descriptors_i (queries) against descriptors_j. Both must be the
// same type: CV_32F (L2 / kd-tree) or CV_8U (Hamming / LSH or linear), same
// width. Output sorted by (distance, index_i, index_j). Empty input gives no
// matches.
Status MatchDescriptors(const cv::Mat& descriptors_i,
                        const cv::Mat& descriptors_j,
                        const MatchingOptions& options,
                        std::vector<FeatureMatch>* matches);

// MatchDescriptors on the frames' descriptors.
Status MatchFrames(const Frame& frame_i, const Frame& frame_j,
                   const MatchingOptions& options,
                   std::vector<FeatureMatch>* matches);

}  // namespace bundle

#endif  // LIBBUNDLE_FEATURES_FEATURE_MATCHER_H_
