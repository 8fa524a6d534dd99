#include "libbundle/bundling/propagation.h"

#include <string>

namespace bundle {

std::vector<std::optional<Pose3d>> PropagatePoses(
    const std::vector<ChunkResult>& chunks, const GlobalResult& global,
    std::vector<FrameResult>* frames) {
  std::vector<std::optional<Pose3d>> poses(frames->size());
  int kf = -1;
  for (size_t c = 0; c < chunks.size(); ++c) {
    const ChunkResult& chunk = chunks[c];
    const bool has_keyframe = chunk.anchor >= 0;
    if (has_keyframe) ++kf;
    for (int k = 0; k < chunk.num_frames; ++k) {
      const int f = chunk.first_frame + k;
      FrameResult& fr = (*frames)[f];
      if (!has_keyframe) {
        if (!poses[f] && fr.reason.empty()) {
          fr.reason = "chunk " + std::to_string(c) + " has no valid frame";
        }
        continue;
      }
      if (!global.keyframe_ok[kf]) {
        if (!poses[f]) fr.reason = global.keyframe_why[kf];
        continue;
      }
      if (!chunk.anchor_from_cam[k]) continue;
      poses[f] = global.problem.pose(global.keyframe_to_problem[kf]) *
                 *chunk.anchor_from_cam[k];
      fr.chunk = static_cast<int>(c);
      fr.reason.clear();
    }
  }
  return poses;
}

}  // namespace bundle
