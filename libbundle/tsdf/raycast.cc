#include "libbundle/tsdf/raycast.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"

namespace bundle {
namespace {

// Depth increment (along the optical axis) that leaves the cell of voxel
// block `block_index` (points whose base voxel lies in the block), starting
// at `point` and moving by `dir` per unit depth.
double DepthToBlockExit(const Vector3d& point, const Vector3d& dir,
                        const Vector3i& block_index, double block_extent) {
  double exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = block_index[a] * block_extent;
    const double hi = lo + block_extent;
    if (dir[a] > 0.0) {
      exit = std::min(exit, (hi - point[a]) / dir[a]);
    } else if (dir[a] < 0.0) {
      exit = std::min(exit, (lo - point[a]) / dir[a]);
    }
  }
  return std::max(exit, 0.0);
}

}  // namespace

bool RaycastOptions::Validate(std::string* error) const {
  std::ostringstream out;
  auto fail = [&](const char* key, double value, const std::string& rule) {
    out << "raycast." << key << " = " << value << "; " << rule;
    if (error != nullptr) *error = out.str();
    return false;
  };
  if (!(min_depth >= 0.0) || !std::isfinite(min_depth)) {
    return fail("min_depth", min_depth, "must be >= 0");
  }
  if (!(max_depth > min_depth) || !std::isfinite(max_depth)) {
    std::ostringstream rule;
    rule << "must be > raycast.min_depth (" << min_depth << ")";
    return fail("max_depth", max_depth, rule.str());
  }
  if (!(min_weight > 0.0) || !std::isfinite(min_weight)) {
    return fail("min_weight", min_weight, "must be > 0");
  }
  if (!(step_factor > 0.0 && step_factor <= 1.0)) {
    return fail("step_factor", step_factor, "must be in (0, 1]");
  }
  return true;
}

StatusOr<RaycastImages> Raycast(const TsdfVolume& volume,
                                const CameraIntrinsics& camera,
                                const Pose3d& world_from_cam,
                                const RaycastOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  if (!camera.Validate(&error)) return InvalidArgument("raycast: " + error);

  RaycastImages images;
  images.depth = cv::Mat(camera.height, camera.width, CV_32FC1, 0.0f);
  images.normals =
      cv::Mat(camera.height, camera.width, CV_32FC3, cv::Scalar::all(0));
  images.color =
      cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar::all(0));
  images.shaded =
      cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar::all(0));

  const double voxel_size = volume.voxel_size();
  const double block_extent = voxel_size * kTsdfBlockSize;
  const double min_weight = options.min_weight;
  const Matrix3d rotation = world_from_cam.RotationMatrix();
  const Vector3d origin = world_from_cam.translation();

  // Box around all blocks (the cells of their base voxels): rays start where
  // they enter it and stop where they leave it.
  if (volume.num_blocks() == 0) return images;
  Vector3i lo = volume.block(0).index;
  Vector3i hi = lo;
  for (int64_t b = 1; b < volume.num_blocks(); ++b) {
    lo = lo.cwiseMin(volume.block(b).index);
    hi = hi.cwiseMax(volume.block(b).index);
  }
  const Vector3d box_lo = block_extent * lo.cast<double>();
  const Vector3d box_hi = block_extent * (hi + Vector3i::Ones()).cast<double>();

  ParallelFor(0, camera.height, options.num_threads, [&](int64_t row) {
    if (InterruptSignal() != 0) return;  // reported below
    const int v = static_cast<int>(row);
    for (int u = 0; u < camera.width; ++u) {
      const Vector3d ray_in_cam((u - camera.cx) / camera.fx,
                                (v - camera.cy) / camera.fy, 1.0);
      const Vector3d dir = rotation * ray_in_cam;  // world, per unit depth
      const double length = ray_in_cam.norm();     // metres per unit depth
      const double min_step = 0.5 * voxel_size / length;
      double z = options.min_depth;
      double z_end = options.max_depth;
      for (int a = 0; a < 3; ++a) {
        if (dir[a] == 0.0) {
          if (origin[a] < box_lo[a] || origin[a] > box_hi[a]) z_end = -1.0;
          continue;
        }
        const double t0 = (box_lo[a] - origin[a]) / dir[a];
        const double t1 = (box_hi[a] - origin[a]) / dir[a];
        z = std::max(z, std::min(t0, t1));
        z_end = std::min(z_end, std::max(t0, t1));
      }
      double prev_z = 0.0;
      double prev_sdf = 0.0;
      bool prev_valid = false;
      double hit_z = -1.0;
      while (z <= z_end) {
        const Vector3d point = origin + z * dir;
        const Vector3i base(
            static_cast<int>(std::floor(point.x() / voxel_size)),
            static_cast<int>(std::floor(point.y() / voxel_size)),
            static_cast<int>(std::floor(point.z() / voxel_size)));
        const Vector3i block_index = TsdfVolume::BlockOfVoxel(base);
        if (volume.FindBlock(block_index) == nullptr) {
          prev_valid = false;
          z += DepthToBlockExit(point, dir, block_index, block_extent) +
               0.01 * min_step;
          continue;
        }
        double sdf = 0.0;
        if (!volume.InterpolateSdf(point, min_weight, &sdf)) {
          prev_valid = false;
          z += min_step;
          continue;
        }
        if (prev_valid && prev_sdf > 0.0 && sdf <= 0.0) {
          // Linear interpolation, then one secant step on the side that
          // still brackets the crossing.
          hit_z = prev_z + (z - prev_z) * prev_sdf / (prev_sdf - sdf);
          double mid_sdf = 0.0;
          if (volume.InterpolateSdf(origin + hit_z * dir, min_weight,
                                    &mid_sdf)) {
            if (mid_sdf > 0.0) {
              hit_z = hit_z + (z - hit_z) * mid_sdf / (mid_sdf - sdf);
            } else if (mid_sdf < 0.0) {
              hit_z =
                  prev_z + (hit_z - prev_z) * prev_sdf / (prev_sdf - mid_sdf);
            }
          }
          break;
        }
        prev_valid = true;
        prev_sdf = sdf;
        prev_z = z;
        z += std::max(options.step_factor * std::abs(sdf) / length, min_step);
      }
      if (hit_z <= 0.0) continue;

      const Vector3d hit = origin + hit_z * dir;
      images.depth.at<float>(v, u) = static_cast<float>(hit_z);
      double sdf = 0.0;
      Vector3d rgb;
      if (volume.InterpolateSdfAndColor(hit, min_weight, &sdf, &rgb)) {
        cv::Vec3b& bgr = images.color.at<cv::Vec3b>(v, u);
        for (int c = 0; c < 3; ++c) {
          bgr[2 - c] = static_cast<uint8_t>(
              std::lround(std::min(255.0, std::max(0.0, rgb[c]))));
        }
      }
      double intensity = 0.2;
      Vector3d gradient;
      if (volume.SdfGradient(hit, /*min_weight=*/1e-9, &gradient) &&
          gradient.norm() > 0.0) {
        const Vector3d normal_in_cam =
            (rotation.transpose() * gradient).normalized();
        images.normals.at<cv::Vec3f>(v, u) =
            cv::Vec3f(static_cast<float>(normal_in_cam.x()),
                      static_cast<float>(normal_in_cam.y()),
                      static_cast<float>(normal_in_cam.z()));
        const double lambert = -normal_in_cam.dot(ray_in_cam / length);
        intensity += 0.8 * std::max(0.0, lambert);
      }
      const uint8_t grey = static_cast<uint8_t>(std::lround(255.0 * intensity));
      images.shaded.at<cv::Vec3b>(v, u) = cv::Vec3b(grey, grey, grey);
    }
  });
  BUNDLE_RETURN_IF_ERROR(CheckInterrupt("during ray casting"));
  return images;
}

}  // namespace bundle
