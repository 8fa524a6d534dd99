#include "libbundle/correspondences/front_end.h"

#include <cmath>

#include "libbundle/frames/depth_timing.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/validation.h"

namespace bundle {

bool FrontEndOptions::Validate(std::string* error) const {
  std::string child_error;
  return ValidateChild(frames.Validate(&child_error), "frames.", child_error,
                       error) &&
         ValidateChild(features.Validate(&child_error), "features.",
                       child_error, error) &&
         ValidateChild(matching.Validate(&child_error), "matching.",
                       child_error, error) &&
         ValidateChild(filters.Validate(&child_error), "filters.", child_error,
                       error);
}

std::vector<FramePair> ChunkPairs(int begin, int last) {
  std::vector<FramePair> pairs;
  for (int i = begin; i <= last; ++i) {
    for (int j = i + 1; j <= last; ++j) pairs.emplace_back(i, j);
  }
  return pairs;
}

std::vector<FramePair> PairsToEarlier(int frame,
                                      const std::vector<int>& earlier) {
  std::vector<FramePair> pairs;
  pairs.reserve(earlier.size());
  for (const int e : earlier) pairs.emplace_back(e, frame);
  return pairs;
}

StatusOr<PairCorrespondences> MatchFramePair(const Frame& frame_i,
                                             const Frame& frame_j,
                                             const FrontEndOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  std::vector<FeatureMatch> matches;
  const Status status =
      MatchFrames(frame_i, frame_j, options.matching, &matches);
  if (!status.ok()) {
    return Status(status.code(), "frames " + std::to_string(frame_i.id) +
                                     " and " + std::to_string(frame_j.id) +
                                     ": " + status.message());
  }
  return FilterMatches(frame_i, frame_j, matches, options.filters);
}

StatusOr<std::vector<PairCorrespondences>> MatchFramePairs(
    const std::vector<Frame>& frames, const std::vector<FramePair>& pairs,
    const FrontEndOptions& options, int num_threads) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  const int n = static_cast<int>(frames.size());
  for (const FramePair& pair : pairs) {
    if (pair.first < 0 || pair.first >= n || pair.second < 0 ||
        pair.second >= n) {
      return InvalidArgument("pair (" + std::to_string(pair.first) + ", " +
                             std::to_string(pair.second) + ") is outside the " +
                             std::to_string(n) + " frames");
    }
  }
  std::vector<PairCorrespondences> results(pairs.size());
  std::vector<Status> statuses(pairs.size());
  ParallelFor(0, static_cast<int64_t>(pairs.size()), num_threads,
              [&](int64_t k) {
                StatusOr<PairCorrespondences> result = MatchFramePair(
                    frames[pairs[k].first], frames[pairs[k].second], options);
                if (result.ok()) {
                  results[k] = std::move(result).value();
                } else {
                  statuses[k] = result.status();
                }
              });
  for (const Status& status : statuses) BUNDLE_RETURN_IF_ERROR(status);
  return results;
}

StatusOr<bool> CompensateDepthTimeFromNeighbor(const Frame& neighbor,
                                               const FrontEndOptions& options,
                                               Frame* frame) {
  const DepthTimingOptions& timing = options.frames.depth_timing;
  auto in_range = [&](const Frame& f) {
    const double offset = std::abs(CorrectedDepthOffset(f, timing));
    return offset >= timing.min_offset_s && offset <= timing.max_offset_s;
  };
  const double dt = neighbor.timestamp - frame->timestamp;
  if (!timing.compensate || !in_range(*frame) || !(std::abs(dt) > 1e-6) ||
      std::abs(dt) > timing.max_neighbor_dt_s) {
    return false;
  }
  StatusOr<PairCorrespondences> pair =
      MatchFramePair(*frame, neighbor, options);
  if (!pair.ok()) return pair.status();
  if (!pair->accepted) return false;
  const double offset = CorrectedDepthOffset(*frame, timing);
  const double neighbor_offset = CorrectedDepthOffset(neighbor, timing);
  Pose3d cam_from_neighbor = pair->cam_i_from_cam_j;
  for (int round = 0; round < kNeighborRounds; ++round) {
    Frame moved = *frame;
    Frame moved_neighbor = neighbor;
    CompensateDepthTime(ColorFromDepthCamera(cam_from_neighbor, dt, offset),
                        timing, &moved);
    if (in_range(neighbor)) {
      CompensateDepthTime(
          ColorFromDepthCamera(cam_from_neighbor, dt, neighbor_offset), timing,
          &moved_neighbor);
    }
    const PairCorrespondences again = FilterMatches(
        moved, moved_neighbor, pair->raw_matches, options.filters);
    if (!again.accepted) break;
    cam_from_neighbor = again.cam_i_from_cam_j;
  }
  CompensateDepthTime(ColorFromDepthCamera(cam_from_neighbor, dt, offset),
                      timing, frame);
  return true;
}

}  // namespace bundle
