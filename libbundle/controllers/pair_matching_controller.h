// The controller of `bundlekit match`: the sparse front end (features,
// matching, BundleFusion's filters; correspondences/front_end.h) on chosen
// frame pairs, with what every stage did, to tune the thresholds for a new
// sensor.
//
// Each frame the pairs need is read and processed once (in parallel). As in
// the bundler, its depth is first moved to its colour time
// (frames.depth_timing; the motion comes from the next frame of the
// sequence, or the previous one for the last frame:
// CompensateDepthTimeFromNeighbor). A bad frame (unreadable or unusable
// images) skips its pairs; with strict it stops the run.
#ifndef LIBBUNDLE_CONTROLLERS_PAIR_MATCHING_CONTROLLER_H_
#define LIBBUNDLE_CONTROLLERS_PAIR_MATCHING_CONTROLLER_H_

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/correspondences/front_end.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/status.h"

namespace bundle {

struct PairMatchingOptions {
  // frames:, features:, matching:, filters: (validated by the caller).
  FrontEndOptions front_end;
  int num_threads = 0;  // <= 0: all
  // A bad frame fails the run (default: skip its pairs and report it).
  bool strict = false;
  // Progress line on stderr (only on a TTY; util/progress.h).
  bool show_progress = true;
};

// A frame's depth/colour time offset and whether its depth was moved to the
// colour time.
struct DepthTime {
  double offset_s = 0.0;  // depth minus colour timestamp, seconds
  bool moved = false;
};

// A pair not matched because one of its frames is bad.
struct SkippedPair {
  int frame_i = 0;
  int frame_j = 0;
  std::string reason;  // InvalidFrameLine of the bad frame
};

struct PairMatchingResult {
  // The frames read (sorted), processed and depth-compensated, with their
  // depth times.
  std::vector<int> frame_ids;
  std::vector<Frame> frames;
  std::vector<DepthTime> times;
  std::map<int, int> slot_of;  // frame index -> position in frames
  // The pairs matched, in the order given, and those skipped.
  std::vector<PairCorrespondences> pairs;
  std::vector<SkippedPair> skipped;

  const Frame& FrameOf(int index) const { return frames[slot_of.at(index)]; }
  int NumAccepted() const;

  // pair.json of pairs[k]: counts after each stage, verdict and reason, the
  // Kabsch cam_i_from_cam_j, filter statistics, the median epipolar
  // (Sampson) distance of the accepted keypoints' pixels under it, the
  // depth times, and the error against ground truth when the frames have it.
  nlohmann::json PairJson(int k) const;
  // correspondences.csv of pairs[k]: frame, keypoint, pixel and 3-D point
  // (metres, that frame's camera) in each frame, descriptor distance.
  std::string CorrespondencesCsv(int k) const;
  // summary.csv: one line per matched pair, then one per skipped pair.
  std::string SummaryCsv() const;
  // The line printed for pairs[k]: "pair I-J: accepted, N correspondences"
  // or "pair I-J: rejected at STAGE (REASON)".
  std::string PairLine(int k) const;
};

// matches.png of pairs[k]: the two colour images as the front end saw them
// (undistorted when it was), side by side, accepted matches green, rejected
// red. Errors: the reader's, IoError when PNG encoding fails.
StatusOr<std::string> MatchImagePng(const PairMatchingResult& result, int k,
                                    const SequenceReader& reader,
                                    const FrameOptions& options);

// What the caller is told before matching (messages for stdout/stderr).
class PairMatchingObserver {
 public:
  virtual ~PairMatchingObserver() = default;
  // Frame `index` could not be used (`why`: the reader's message).
  virtual void OnBadFrame(int index, const std::string& why) {}
  // A pair is skipped for a bad frame.
  virtual void OnSkippedPair(const SkippedPair& pair) {}
};

class PairMatchingController {
 public:
  explicit PairMatchingController(const PairMatchingOptions& options)
      : options_(options) {}

  // Matches `pairs` (frame indices, first < second, within the reader).
  // Errors: the first bad frame's with options.strict (saying nothing was
  // written), Cancelled from the reader, DataError when every pair has a
  // bad frame, the front end's.
  StatusOr<PairMatchingResult> Run(const SequenceReader& reader,
                                   const std::vector<FramePair>& pairs,
                                   PairMatchingObserver* observer) const;

 private:
  // Reads and processes frame_ids; a bad frame's status is in *statuses.
  void ReadFrames(const SequenceReader& reader, PairMatchingResult* result,
                  std::vector<Status>* statuses) const;
  // Moves each needed frame's depth to its colour time.
  Status CompensateDepthTimes(const std::vector<Frame>& raw,
                              const std::vector<bool>& needed,
                              const std::map<int, std::string>& bad_frames,
                              int num_frames, PairMatchingResult* result) const;

  const PairMatchingOptions options_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_PAIR_MATCHING_CONTROLLER_H_
