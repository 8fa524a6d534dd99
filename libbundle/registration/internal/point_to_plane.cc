#include "libbundle/registration/internal/point_to_plane.h"

namespace bundle {
namespace internal {

Pose3d PointToPlaneObjective::Increment(const Vector6d& x,
                                        const Vector3d& center) const {
  return Pose3d(QuaternionExp(Vector3d(x.head<3>())), Vector3d(x.tail<3>()));
}

}  // namespace internal
}  // namespace bundle
