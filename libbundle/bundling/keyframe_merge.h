// A chunk's keyframe (BundleFusion, Dai et al., TOG 2017, sec. 4.2): the
// chunk's keypoints transformed into the keyframe's camera, each track of
// observations linked by accepted correspondences merged into one averaged
// point; tracks seen in more frames first.
#ifndef LIBBUNDLE_BUNDLING_KEYFRAME_MERGE_H_
#define LIBBUNDLE_BUNDLING_KEYFRAME_MERGE_H_

#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "libbundle/bundling/frame_stage.h"
#include "libbundle/correspondences/correspondence_filter.h"
#include "libbundle/geometry/pose.h"

namespace bundle {

// chunk: the chunk's frames; anchor: local index of the keyframe;
// anchor_from_cam: local pose of each frame (nullopt: not placed, its
// keypoints are left out); pairs: the chunk's matched pairs in local
// indices, of which the accepted ones not in `removed` link tracks. The
// keyframe keeps the anchor's id, times, camera, GT and dense cache, at
// most max_features keypoints (a track's descriptor and detector values
// are its earliest observation's, its pixel the projection of the averaged
// point) and their descriptor rows.
Frame MergeKeyframe(const std::vector<StageFrame>& chunk, int anchor,
                    const std::vector<std::optional<Pose3d>>& anchor_from_cam,
                    const std::vector<PairCorrespondences>& pairs,
                    const std::set<std::pair<int, int>>& removed,
                    int max_features);

}  // namespace bundle

#endif  // LIBBUNDLE_BUNDLING_KEYFRAME_MERGE_H_
