// The sparse front end as one unit: the options tree whose defaults are
// BundleFusion's (configs/default.yaml sections frames:, features:,
// matching:, filters:), pair selection for the bundler, and matching +
// filtering of frame pairs.
#ifndef LIBBUNDLE_CORRESPONDENCES_FRONT_END_H_
#define LIBBUNDLE_CORRESPONDENCES_FRONT_END_H_

#include <string>
#include <utility>
#include <vector>

#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/features/feature_extractor.h"
#include "libbundle/features/feature_matcher.h"
#include "libbundle/frames/frame.h"
#include "libbundle/util/status.h"

namespace bundle {

struct FrontEndOptions {
  FrameOptions frames;
  FeatureOptions features;
  MatchingOptions matching;
  FilterOptions filters;

  // Validates the children; messages name the full key ("filters.…").
  bool Validate(std::string* error) const;
};

// A frame pair (i, j) with i < j in the caller's numbering.
using FramePair = std::pair<int, int>;

// Every pair (i, j), begin <= i < j <= last, in lexicographic order: the
// pairs of a chunk [begin, last] (BundleFusion's local solve).
std::vector<FramePair> ChunkPairs(int begin, int last);

// (e, frame) for every e in `earlier` (kept in the given order): one new
// (key)frame against earlier ones (BundleFusion's global matching).
std::vector<FramePair> PairsToEarlier(int frame,
                                      const std::vector<int>& earlier);

// Matches and filters one pair. InvalidArgument for bad options or for
// frames with different descriptor types.
StatusOr<PairCorrespondences> MatchFramePair(const Frame& frame_i,
                                             const Frame& frame_j,
                                             const FrontEndOptions& options);

// MatchFramePair for every pair (indices into `frames`) on up to
// num_threads threads (<= 0: all). Output in the order of `pairs`, equal
// for every thread count.
StatusOr<std::vector<PairCorrespondences>> MatchFramePairs(
    const std::vector<Frame>& frames, const std::vector<FramePair>& pairs,
    const FrontEndOptions& options, int num_threads);

// Depth/colour time offset compensation of one frame without poses (the
// front end alone, e.g. `bundlekit match`): `neighbor` is a frame close in
// time (the next or previous one of the sequence). The two are matched and
// filtered; the Kabsch pose over their time difference gives the camera's
// velocity (constant in between), both frames are moved to their colour
// times with it, the raw matches re-filtered and the velocity re-estimated
// (kNeighborRounds times, so the estimate is not biased by the asynchrony
// it corrects); then *frame is compensated (depth_timing.h). Returns false,
// with *frame unchanged, when frames.depth_timing says there is nothing to
// do, the neighbour is too far in time or the pair is not accepted.
constexpr int kNeighborRounds = 2;
StatusOr<bool> CompensateDepthTimeFromNeighbor(const Frame& neighbor,
                                               const FrontEndOptions& options,
                                               Frame* frame);

}  // namespace bundle

#endif  // LIBBUNDLE_CORRESPONDENCES_FRONT_END_H_
