// Association and rejection of ICP pairs (Rusinkiewicz & Levoy 2001, the
// "matching" and "rejecting" steps): every source sample, moved by the
// current target_from_source, finds a partner on the target and the pair is
// kept unless it is too far, the normals disagree, the intensities differ or
// (over all pairs) it is farther than a factor times the median distance.
//
// Targets: ProjectiveTarget (project into the target's image, take that
// pixel: KinectFusion's projective data association) and
// NearestNeighborTarget (the exact nearest target point, FLANN kd-tree).
// ProjectiveTarget is final and inline so that the association loop, a
// template on the target type, runs without a virtual call per sample.
#ifndef LIBBUNDLE_REGISTRATION_ASSOCIATION_H_
#define LIBBUNDLE_REGISTRATION_ASSOCIATION_H_

#include <cmath>
#include <memory>
#include <vector>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/registration/icp_frame.h"
#include "libbundle/registration/icp_options.h"
#include "libbundle/registration/sampling.h"

namespace bundle {

// An association of the current iteration, in the target's frame.
struct IcpPair {
  bool valid = false;         // kept by every rejection test
  Vector3d source_point;      // untransformed (for Levenberg-Marquardt)
  Vector3d p;                 // T * source point
  Vector3d n_p;               // R * source normal
  Vector3d q;                 // the partner on the target
  Vector3d n_q;               // its normal
  double distance = 0;        // |p - q|, metres
  bool has_color = false;     // the colour residual is set
  double color_residual = 0;  // I_target(pi(p)) - I_source
  Vector3d color_gradient;    // d I_target / d p
};

class ProjectiveTarget;

// Where the transformed source points find their partners.
class IcpTarget {
 public:
  virtual ~IcpTarget() = default;
  // The partner of p (target frame) and its normal; false: none.
  virtual bool Find(const Vector3d& p, Vector3d* q, Vector3d* n_q) const = 0;
  // Target intensity at the projection of p and its derivative by p; false
  // when the target has no intensity there.
  virtual bool Intensity(const Vector3d& p, double* value,
                         Vector3d* d_dpoint) const {
    return false;
  }
  // This target when it is projective (the association loop's fast path).
  virtual const ProjectiveTarget* AsProjective() const { return nullptr; }
};

// The pixel of the target level that p projects to (rounded to the nearest;
// `border` pixels of the image edge excluded), and the target's intensity
// bilinearly interpolated at the projection. Keeps a reference to `level`.
class ProjectiveTarget final : public IcpTarget {
 public:
  ProjectiveTarget(const IcpLevel& level, int border)
      : level_(level), border_(border) {}

  bool Find(const Vector3d& p, Vector3d* q, Vector3d* n_q) const override {
    if (!(p.z() > 0)) return false;
    const CameraIntrinsics& cam = level_.camera;
    const double u = cam.fx * p.x() / p.z() + cam.cx;
    const double v = cam.fy * p.y() / p.z() + cam.cy;
    if (!(u > -0.5 && v > -0.5 && u < cam.width - 0.5 && v < cam.height - 0.5))
      return false;
    // u, v > -0.5: truncation of u + 0.5 rounds to nearest like lround.
    const int ui = static_cast<int>(u + 0.5);
    const int vi = static_cast<int>(v + 0.5);
    if (ui < border_ || vi < border_ || ui >= cam.width - border_ ||
        vi >= cam.height - border_) {
      return false;
    }
    const cv::Vec3f& vertex = level_.vertices.at<cv::Vec3f>(vi, ui);
    const cv::Vec3f& normal = level_.normals.at<cv::Vec3f>(vi, ui);
    if (!IsValidMapEntry(vertex) || !IsValidMapEntry(normal)) return false;
    *q = MapEntryToVector(vertex);
    *n_q = MapEntryToVector(normal);
    return true;
  }

  bool Intensity(const Vector3d& p, double* value,
                 Vector3d* d_dpoint) const override {
    if (level_.intensity.empty() || !(p.z() > 0)) return false;
    const CameraIntrinsics& cam = level_.camera;
    const double inv_z = 1.0 / p.z();
    const double u = cam.fx * p.x() * inv_z + cam.cx;
    const double v = cam.fy * p.y() * inv_z + cam.cy;
    if (!(u >= 0 && v >= 0 && u < cam.width - 1 && v < cam.height - 1))
      return false;
    const int x0 = static_cast<int>(u);
    const int y0 = static_cast<int>(v);
    const double ax = u - x0;
    const double ay = v - y0;
    const double gx = Bilinear(level_.gradient_x, x0, y0, ax, ay);
    const double gy = Bilinear(level_.gradient_y, x0, y0, ax, ay);
    if (!std::isfinite(gx) || !std::isfinite(gy)) return false;
    *value = Bilinear(level_.intensity, x0, y0, ax, ay);
    // d pi / d p = [fx/z 0 -fx x/z^2; 0 fy/z -fy y/z^2].
    *d_dpoint =
        Vector3d(gx * cam.fx * inv_z, gy * cam.fy * inv_z,
                 -(gx * cam.fx * p.x() + gy * cam.fy * p.y()) * inv_z * inv_z);
    return true;
  }

  const ProjectiveTarget* AsProjective() const override { return this; }

 private:
  static float Bilinear(const cv::Mat& image, int x0, int y0, double ax,
                        double ay) {
    const float* r0 = image.ptr<float>(y0);
    const float* r1 = image.ptr<float>(y0 + 1);
    return static_cast<float>((1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
                              ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]));
  }

  const IcpLevel& level_;
  int border_;
};

// The nearest cloud point (exact: single kd-tree, unbounded checks), no
// intensity. Keeps a reference to `cloud` (not empty; normals of its size).
class NearestNeighborTarget final : public IcpTarget {
 public:
  explicit NearestNeighborTarget(const IcpPointCloud& cloud);
  ~NearestNeighborTarget() override;
  bool Find(const Vector3d& p, Vector3d* q, Vector3d* n_q) const override;

 private:
  struct Index;  // FLANN's, in the .cc
  const IcpPointCloud& cloud_;
  std::unique_ptr<Index> index_;
};

// Associates samples with a target and applies the rejection tests of
// IcpOptions (max_distance, max_normal_angle_deg, max_color_difference,
// median_rejection_factor). With color_weight > 0 kept pairs carry the
// colour residual where both sides have intensity.
class Associator {
 public:
  explicit Associator(const IcpOptions& options);

  // Transforms a sample by (R, t), finds its partner and applies the per-pair
  // rejection tests; false (and pair->valid = false) when rejected.
  // TargetType: IcpTarget, or ProjectiveTarget for the inlined loop.
  template <typename TargetType>
  bool Match(const IcpSample& s, const TargetType& target,
             const Eigen::Matrix3d& R, const Vector3d& t, IcpPair* pair) const;

  // One pair per sample into *pairs (in sample order), then the median
  // rejection; returns the number of kept pairs. Parallel over
  // options.num_threads; the result does not depend on it.
  int Associate(const std::vector<IcpSample>& samples, const IcpTarget& target,
                const Pose3d& target_from_source, std::vector<IcpPair>* pairs);

 private:
  // Median rejection over the valid pairs; returns the number kept.
  int RejectByMedian(std::vector<IcpPair>* pairs);

  const IcpOptions& options_;
  double cos_max_angle_;
  bool check_color_;
  bool angle_check_;
  bool use_color_;
  std::vector<double> distances_;  // scratch of RejectByMedian
};

template <typename TargetType>
bool Associator::Match(const IcpSample& s, const TargetType& target,
                       const Eigen::Matrix3d& R, const Vector3d& t,
                       IcpPair* pair) const {
  pair->valid = false;
  pair->has_color = false;
  pair->source_point = s.point;
  pair->p = R * s.point + t;
  pair->n_p = R * s.normal;
  if (!target.Find(pair->p, &pair->q, &pair->n_q)) return false;
  pair->distance = (pair->p - pair->q).norm();
  if (pair->distance > options_.max_distance) return false;
  if (angle_check_ && pair->n_p.dot(pair->n_q) < cos_max_angle_) {
    return false;
  }
  if ((use_color_ || check_color_) && std::isfinite(s.intensity)) {
    double value;
    Vector3d gradient;
    if (target.Intensity(pair->p, &value, &gradient)) {
      const double diff = value - s.intensity;
      if (check_color_ && std::abs(diff) > options_.max_color_difference) {
        return false;
      }
      pair->has_color = use_color_;
      pair->color_residual = diff;
      pair->color_gradient = gradient;
    }
  }
  pair->valid = true;
  return true;
}

}  // namespace bundle

#endif  // LIBBUNDLE_REGISTRATION_ASSOCIATION_H_
