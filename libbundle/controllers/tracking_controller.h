// The controller of `bundlekit track`: dense ICP tracking of a sequence (the
// KinectFusion baseline, libbundle/tracking) frame by frame, with the bad
// and lost frames a run meets and the error of the result against ground
// truth.
//
// Each frame is read and preprocessed (undistortion and range gating only;
// the tracker filters its own copy), then tracked. A frame that cannot be
// read or preprocessed is a bad frame: skipped and marked invalid (with
// options.strict it stops the run). A frame the tracker loses is marked
// invalid and tracking goes on from the last good pose; after
// tracking.max_consecutive_lost lost frames in a row the run stops and the
// frames not tracked are marked invalid (TrackingResult::stopped).
#ifndef LIBBUNDLE_CONTROLLERS_TRACKING_CONTROLLER_H_
#define LIBBUNDLE_CONTROLLERS_TRACKING_CONTROLLER_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/tracking/tracker.h"
#include "libbundle/util/status.h"

namespace bundle {

struct TrackingRunOptions {
  // The tracker (tracking: and tsdf: sections), validated by the caller.
  TrackerOptions tracker;
  // Frames of the reader to track (from the start); <= 0 = all.
  int max_frames = 0;
  // Threads of the frame preprocessing (<= 0: all).
  int num_threads = 0;
  // A bad frame stops the run (default: skip it and mark it invalid).
  bool strict = false;
  // Progress line on stderr (only on a TTY; util/progress.h).
  bool show_progress = true;
};

struct TrackingResult {
  std::string sequence_name;  // as given to Run
  std::string format;         // the reader's
  std::string camera;         // the camera's name
  TrackerOptions options;
  int tracking_width = 0;  // the images the tracker sees (downsampled)
  int tracking_height = 0;
  int num_frames = 0;       // frames of the run
  int num_tracked = 0;      // frames the tracker saw (> 0)
  int num_lost = 0;         // bad, lost and untracked frames
  int num_handled = 0;      // frames [0, num_handled) were read
  std::string stopped;      // why the run stopped early; empty: it did not
  double tracking_s = 0.0;  // the tracker's own time
  double total_s = 0.0;     // the whole Run
  // One pose per frame (invalid ones at identity, valid = false) and the
  // ground truth of the frames that have one.
  Trajectory estimate;
  Trajectory ground_truth;
  // report.json's "per_frame" (index, timestamp, valid, iterations, inliers,
  // rms_m, termination, times, message) and "invalid" (frame, reason).
  nlohmann::json per_frame = nlohmann::json::array();
  nlohmann::json invalid = nlohmann::json::array();
  // ATE against the ground truth; ate_error says why it is absent when there
  // is ground truth.
  std::optional<AteResult> ate;
  std::string ate_error;

  double MsPerFrame() const { return 1000.0 * tracking_s / num_tracked; }
  // report.json of `bundlekit track` (keys sorted): sequence, format, camera,
  // method, mode, metric, color_weight, sampling, association,
  // tracking_size, frames, tracked_frames, lost_frames, stopped (when set),
  // ms_per_frame, per_frame, invalid, ate or ate_error (with ground truth),
  // total_seconds.
  nlohmann::json ToJson() const;
};

// The --method of `bundlekit track` a set of options amounts to: icp
// (frame_to_frame), rgbd (frame_to_model with a colour term) or icp-model.
std::string TrackingMethodName(const TrackerOptions& options);

// What the caller is told during a run (messages for stderr).
class TrackingObserver {
 public:
  virtual ~TrackingObserver() = default;
  // Frame `index` could not be used (`why`: the reader's or preprocessing's
  // message); it is skipped.
  virtual void OnBadFrame(int index, const std::string& why) {}
  // The tracker lost a frame (`message` names it and why).
  virtual void OnLostFrame(const std::string& message) {}
};

class TrackingController {
 public:
  explicit TrackingController(const TrackingRunOptions& options);

  // Tracks the frames of `reader`. Errors: DataError for a sequence without
  // frames, InvalidArgument for an image size that does not halve into the
  // tracker's levels, the first bad frame's with options.strict (a message
  // saying nothing was written), Cancelled from the reader, DataError when
  // the tracker fails on a frame or no frame could be tracked.
  StatusOr<TrackingResult> Run(const SequenceReader& reader,
                               const std::string& sequence_name,
                               TrackingObserver* observer) const;

 private:
  const TrackingRunOptions options_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_TRACKING_CONTROLLER_H_
