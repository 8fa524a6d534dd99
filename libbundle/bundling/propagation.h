// Propagation (BundleFusion, Dai et al., TOG 2017, sec. 4.3): every frame's
// pose is its keyframe's global pose times its chunk-local pose.
#ifndef LIBBUNDLE_BUNDLING_PROPAGATION_H_
#define LIBBUNDLE_BUNDLING_PROPAGATION_H_

#include <optional>
#include <vector>

#include "libbundle/bundling/bundling_summary.h"
#include "libbundle/bundling/chunk_stage.h"
#include "libbundle/bundling/global_stage.h"
#include "libbundle/geometry/pose.h"

namespace bundle {

// world_from_cam of every frame of *frames (indexed by sequence frame) that
// a chunk placed and whose keyframe kept a global pose; a frame shared by
// two chunks takes the later chunk's. Sets FrameResult::chunk of the placed
// frames and clears their reason; a frame left out gets the reason (its
// chunk has no valid frame, its keyframe lost its global pose) unless it
// has one.
std::vector<std::optional<Pose3d>> PropagatePoses(
    const std::vector<ChunkResult>& chunks, const GlobalResult& global,
    std::vector<FrameResult>* frames);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_PROPAGATION_H_
