// The final refinement over all frames (beyond BundleFusion, which stops at
// the keyframes): one problem over every placed frame with every sparse
// correspondence that survived the chunk and global solves, plus dense
// terms between overlapping frames (neighbours at power-of-two offsets and
// the frames of matched pairs, kept when their view directions differ by
// less than refine.max_view_angle_deg and dense verification agrees),
// solved coarse to fine over refine.dense_level_widths (the first level on
// the caches the front end built, finer ones on caches re-built from the
// sequence). The result is rejected when it moves a frame more than
// refine.max_pose_change.
#ifndef LIBBUNDLE_BUNDLING_REFINEMENT_STAGE_H_
#define LIBBUNDLE_BUNDLING_REFINEMENT_STAGE_H_

#include <optional>
#include <vector>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/global_stage.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/io/sequence.h"

namespace bundle {

class RefinementStage {
 public:
  // `reader`: the sequence the finer dense levels re-read their frames
  // from (must outlive the stage); null: only the first level runs, and the
  // summary's message says that the finer ones were skipped.
  RefinementStage(const BundlingOptions& options, int num_threads,
                  const SequenceReader* reader = nullptr)
      : options_(options), num_threads_(num_threads), reader_(reader) {}

  // *poses: per sequence frame, the propagated world_from_cam (nullopt: not
  // placed); replaced by the refined poses when the refinement is applied.
  // *dense: the dense cache of every sequence frame; those of the placed
  // frames are moved into the problem. With refine.enabled = false nothing
  // changes and the summary says so. summary.solves: one per dense level
  // solved.
  LevelSummary Run(const std::vector<ChunkResult>& chunks,
                   const GlobalResult& global, std::vector<DenseFrame>* dense,
                   std::vector<std::optional<Pose3d>>* poses) const;

 private:
  const BundlingOptions& options_;
  int num_threads_;
  const SequenceReader* reader_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_REFINEMENT_STAGE_H_
