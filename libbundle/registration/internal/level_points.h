// The valid pixels of a pyramid level as point lists, shared by the point
// clouds of icp_frame.h and the sampling of sampling.h.
#ifndef LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_POINTS_H_
#define LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_POINTS_H_

#include <vector>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/registration/icp_frame.h"

namespace bundle {
namespace internal {

// Appends the valid points of a level (finite vertex and normal) in pixel
// order: point and normal, and when not null the pixel position and the
// intensity (NaN when the level has none).
void CollectLevel(const IcpLevel& level, std::vector<Vector3d>* points,
                  std::vector<Vector3d>* normals,
                  std::vector<Eigen::Vector2i>* pixels,
                  std::vector<double>* intensities);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_INTERNAL_LEVEL_POINTS_H_
