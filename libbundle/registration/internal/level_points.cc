#include "libbundle/registration/internal/level_points.h"

#include "libbundle/registration/internal/icp_common.h"

namespace bundle {
namespace internal {

void CollectLevel(const IcpLevel& level, std::vector<Vector3d>* points,
                  std::vector<Vector3d>* normals,
                  std::vector<Eigen::Vector2i>* pixels,
                  std::vector<double>* intensities) {
  const size_t size = level.vertices.total();
  points->reserve(size);
  normals->reserve(size);
  if (pixels != nullptr) pixels->reserve(size);
  if (intensities != nullptr) intensities->reserve(size);
  for (int v = 0; v < level.vertices.rows; ++v) {
    const cv::Vec3f* vrow = level.vertices.ptr<cv::Vec3f>(v);
    const cv::Vec3f* nrow = level.normals.ptr<cv::Vec3f>(v);
    for (int u = 0; u < level.vertices.cols; ++u) {
      if (!IsValidMapEntry(vrow[u]) || !IsValidMapEntry(nrow[u])) continue;
      points->push_back(MapEntryToVector(vrow[u]));
      normals->push_back(MapEntryToVector(nrow[u]));
      if (pixels != nullptr) pixels->emplace_back(u, v);
      if (intensities != nullptr) {
        intensities->push_back(
            level.intensity.empty() ? kNaN : level.intensity.at<float>(v, u));
      }
    }
  }
}

}  // namespace internal
}  // namespace bundle
