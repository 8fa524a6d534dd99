#include "libbundle/bundling/keyframe_merge.h"

#include <algorithm>
#include <map>
#include <numeric>

namespace bundle {
namespace {

// Union-find over the chunk's keypoints.
struct DisjointSets {
  explicit DisjointSets(int n) : parent(n) {
    std::iota(parent.begin(), parent.end(), 0);
  }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<int> parent;
};

}  // namespace

Frame MergeKeyframe(const std::vector<StageFrame>& chunk, int anchor,
                    const std::vector<std::optional<Pose3d>>& anchor_from_cam,
                    const std::vector<PairCorrespondences>& pairs,
                    const std::set<std::pair<int, int>>& removed,
                    int max_features) {
  const int n = static_cast<int>(chunk.size());
  std::vector<int> offset(n + 1, 0);
  for (int k = 0; k < n; ++k) {
    const int count = anchor_from_cam[k].has_value()
                          ? static_cast<int>(chunk[k].frame.keypoints.size())
                          : 0;
    offset[k + 1] = offset[k] + count;
  }
  DisjointSets sets(offset[n]);
  for (const PairCorrespondences& pair : pairs) {
    if (!pair.accepted || removed.count({pair.frame_i, pair.frame_j})) continue;
    if (!anchor_from_cam[pair.frame_i] || !anchor_from_cam[pair.frame_j]) {
      continue;
    }
    for (const Correspondence& c : pair.correspondences) {
      sets.Union(offset[pair.frame_i] + c.keypoint_i,
                 offset[pair.frame_j] + c.keypoint_j);
    }
  }
  // Tracks by root (the smallest node: the earliest observation).
  struct Track {
    int root = 0;
    int count = 0;
    Vector3d sum = Vector3d::Zero();
  };
  std::map<int, Track> tracks;
  for (int k = 0; k < n; ++k) {
    if (!anchor_from_cam[k]) continue;
    const Pose3d& anchor_from_k = *anchor_from_cam[k];
    for (int p = 0; p < offset[k + 1] - offset[k]; ++p) {
      const int root = sets.Find(offset[k] + p);
      Track& track = tracks[root];
      track.root = root;
      ++track.count;
      track.sum += anchor_from_k * chunk[k].frame.keypoints[p].point_in_cam;
    }
  }
  std::vector<Track> ordered;
  ordered.reserve(tracks.size());
  for (const auto& entry : tracks) ordered.push_back(entry.second);
  std::stable_sort(
      ordered.begin(), ordered.end(),
      [](const Track& a, const Track& b) { return a.count > b.count; });
  const Frame& base = chunk[anchor].frame;
  Frame keyframe;
  keyframe.id = base.id;
  keyframe.timestamp = base.timestamp;
  keyframe.depth_timestamp = base.depth_timestamp;
  keyframe.camera = base.camera;
  keyframe.world_from_cam_gt = base.world_from_cam_gt;
  keyframe.dense = base.dense;
  std::vector<int> rows;
  std::vector<const cv::Mat*> sources;
  for (const Track& track : ordered) {
    if (static_cast<int>(keyframe.keypoints.size()) >= max_features) break;
    const Vector3d point = track.sum / track.count;
    if (!(point.z() > 0.0)) continue;
    const int k = static_cast<int>(
        std::upper_bound(offset.begin(), offset.end(), track.root) -
        offset.begin() - 1);
    const int p = track.root - offset[k];
    Keypoint keypoint = chunk[k].frame.keypoints[p];
    keypoint.point_in_cam = point;
    Vector2d pixel;
    base.camera.Project(point, &pixel);
    keypoint.pixel = pixel.cast<float>();
    keyframe.keypoints.push_back(keypoint);
    rows.push_back(p);
    sources.push_back(&chunk[k].frame.descriptors);
  }
  if (!rows.empty()) {
    keyframe.descriptors.create(static_cast<int>(rows.size()), sources[0]->cols,
                                sources[0]->type());
    for (size_t r = 0; r < rows.size(); ++r) {
      sources[r]->row(rows[r]).copyTo(keyframe.descriptors.row(r));
    }
  }
  return keyframe;
}

}  // namespace bundle
