#include "libbundle/tracking/icp.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>

#include <glog/logging.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <flann/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/frames/depth_filter.h"
#include "libbundle/geometry/alignment.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/timer.h"
#include "libbundle/util/validation.h"

namespace bundle {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int64_t kBlockSize = 1024;

bool IsFinite(const cv::Vec3f& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
bool IsFinite(const Vector3d& v) { return v.allFinite(); }
Vector3d ToVector(const cv::Vec3f& v) { return Vector3d(v[0], v[1], v[2]); }

std::string Key(const std::string& prefix, const std::string& field) {
  return prefix.empty() ? field : prefix + "." + field;
}

// A selected source point, in the source camera's frame.
struct Sample {
  Vector3d point;
  Vector3d normal;
  double intensity = kNaN;  // NaN: none
};

// A kept association of the current iteration, in the target's frame.
struct Pair {
  bool valid = false;
  Vector3d source_point;  // untransformed (for Levenberg-Marquardt)
  Vector3d p;             // T * source point
  Vector3d n_p;           // R * source normal
  Vector3d q;
  Vector3d n_q;
  double distance = 0;
  bool has_color = false;
  double color_residual = 0;  // I_target(pi(p)) - I_source
  Vector3d color_gradient;    // d I_target / d p
};

// Where the transformed source points find their partners.
class Target {
 public:
  virtual ~Target() = default;
  virtual bool Find(const Vector3d& p, Vector3d* q, Vector3d* n_q) const = 0;
  // Target intensity at the projection of p and its derivative by p.
  virtual bool Intensity(const Vector3d& p, double* value,
                         Vector3d* d_dpoint) const {
    return false;
  }
};

float Bilinear(const cv::Mat& image, int x0, int y0, double ax, double ay) {
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y0 + 1);
  return static_cast<float>((1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
                            ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]));
}

class ProjectiveTarget final : public Target {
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
    if (!IsFinite(vertex) || !IsFinite(normal)) return false;
    *q = ToVector(vertex);
    *n_q = ToVector(normal);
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

 private:
  const IcpLevel& level_;
  int border_;
};

class NearestNeighborTarget final : public Target {
 public:
  explicit NearestNeighborTarget(const IcpPointCloud& cloud)
      : cloud_(cloud), data_(3 * cloud.points.size()) {
    for (size_t i = 0; i < cloud.points.size(); ++i) {
      for (int k = 0; k < 3; ++k) data_[3 * i + k] = cloud.points[i][k];
    }
    const flann::Matrix<float> matrix(data_.data(), cloud.points.size(), 3);
    index_ =
        std::make_unique<Index>(matrix, flann::KDTreeSingleIndexParams(15));
    index_->buildIndex();
  }

  bool Find(const Vector3d& p, Vector3d* q, Vector3d* n_q) const override {
    const float query[3] = {static_cast<float>(p.x()),
                            static_cast<float>(p.y()),
                            static_cast<float>(p.z())};
    flann::KNNSimpleResultSet<float> result(1);
    index_->findNeighbors(result, query, flann::SearchParams(-1, 0.0f));
    if (result.size() == 0) return false;
    size_t index = 0;
    float distance = 0;
    result.copy(&index, &distance, 1);
    *q = cloud_.points[index];
    *n_q = cloud_.normals[index];
    return true;
  }

 private:
  using Index = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;
  const IcpPointCloud& cloud_;
  std::vector<float> data_;
  std::unique_ptr<Index> index_;
};

// The normal equations of one iteration (H upper triangle while summing).
struct NormalEquations {
  Matrix6d H = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero();
  double cost = 0;          // sum of squared weighted residuals
  double geometric_sq = 0;  // sum of squared point-to-plane residuals
  Vector3d center_sum = Vector3d::Zero();  // sum of (p + q) / 2
  int64_t count = 0;

  // H += J J^T (upper triangle), b += J r.
  void Add(const Vector6d& J, double r) {
    for (int i = 0; i < 6; ++i) {
      const double Ji = J[i];
      for (int j = i; j < 6; ++j) H(i, j) += Ji * J[j];
      b[i] += Ji * r;
    }
    cost += r * r;
  }
  NormalEquations& operator+=(const NormalEquations& o) {
    H += o.H;
    b += o.b;
    cost += o.cost;
    geometric_sq += o.geometric_sq;
    center_sum += o.center_sum;
    count += o.count;
    return *this;
  }
};

// Adds the rows of one pair: the point-to-plane (symmetric = false) or the
// symmetric residual and the colour residual. Symmetric rows are linearised
// about the origin; CenterSymmetric moves them to the pairs' centroid.
inline void AddPairRows(const Pair& pair, bool symmetric, double color_weight,
                        NormalEquations* eq) {
  Vector6d J;
  double r;
  const double plane = (pair.p - pair.q).dot(pair.n_q);
  if (symmetric) {
    const Vector3d n = pair.n_p + pair.n_q;
    r = (pair.p - pair.q).dot(n);
    J.head<3>() = (pair.p + pair.q).cross(n);
    J.tail<3>() = n;
    eq->center_sum += 0.5 * (pair.p + pair.q);
  } else {
    r = plane;
    J.head<3>() = pair.p.cross(pair.n_q);
    J.tail<3>() = pair.n_q;
  }
  eq->Add(J, r);
  eq->geometric_sq += plane * plane;
  ++eq->count;
  if (pair.has_color && color_weight > 0) {
    const Vector3d& g = pair.color_gradient;
    Vector6d Jc;
    // Symmetric: M x ~ x + 2 a x (x - c) + t to first order.
    Jc.head<3>() =
        symmetric ? Vector3d(2.0 * pair.p.cross(g)) : Vector3d(pair.p.cross(g));
    Jc.tail<3>() = g;
    eq->Add(color_weight * Jc, color_weight * pair.color_residual);
  }
}

// Mirrors H's upper triangle.
void Symmetrize(NormalEquations* eq) {
  eq->H.triangularView<Eigen::StrictlyLower>() =
      eq->H.transpose().triangularView<Eigen::StrictlyLower>();
}

// The symmetric rows about the origin, J = [u; v], moved to the centre c:
// [u - 2 c x v; v] = A J with A = [I, -2 [c]x; 0, I], so H <- A H A^T and
// b <- A b. Returns c.
Vector3d CenterSymmetric(NormalEquations* eq) {
  if (eq->count == 0) return Vector3d::Zero();
  const Vector3d center = eq->center_sum / static_cast<double>(eq->count);
  Matrix6d A = Matrix6d::Identity();
  A.block<3, 3>(0, 3) = -2.0 * Skew(center);
  eq->H = A * eq->H * A.transpose();
  eq->b = A * eq->b;
  return center;
}

// Solves H x = -b over the eigen-directions that are constrained.
Vector6d SolveTruncated(const Matrix6d& H, const Vector6d& b, double ratio,
                        double* eigenvalue_ratio, int* num_degenerate) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> solver(H);
  const Vector6d& values = solver.eigenvalues();
  const double largest = values(5);
  *eigenvalue_ratio = largest > 0 ? std::max(0.0, values(0)) / largest : 0;
  *num_degenerate = 0;
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    if (!(largest > 0) || values(k) <= ratio * largest) {
      ++*num_degenerate;
      continue;
    }
    const Vector6d v = solver.eigenvectors().col(k);
    x -= (v.dot(b) / values(k)) * v;
  }
  return x;
}

Pose3d IncrementFromTangent(const Vector6d& x) {
  return Pose3d(QuaternionExp(Vector3d(x.head<3>())), Vector3d(x.tail<3>()));
}

// Rusinkiewicz 2019: the half rotation a tan(theta) and the scaled
// translation t / cos(theta) about `center` to the full transform
// x -> R (R (x - c) + t) + c.
Pose3d SymmetricIncrement(const Vector6d& x, const Vector3d& center) {
  const Vector3d a_tan = x.head<3>();
  const double tan_theta = a_tan.norm();
  const double theta = std::atan(tan_theta);
  Eigen::Quaterniond half = Eigen::Quaterniond::Identity();
  if (tan_theta > 0) {
    half = Eigen::Quaterniond(Eigen::AngleAxisd(theta, a_tan / tan_theta));
  }
  const Vector3d t = x.tail<3>() * std::cos(theta);
  const Eigen::Quaterniond full = half * half;
  return Pose3d(full, half * t - (full * center) + center);
}

struct LevelInput {
  const std::vector<Sample>* samples;
  const Target* target;
  // The same target when it is projective (the inlined fast path).
  const ProjectiveTarget* projective;
  bool use_color;
  int max_iterations;
};

class Aligner {
 public:
  explicit Aligner(const IcpOptions& options) : options_(options) {
    cos_max_angle_ = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
    check_color_ = options.max_color_difference < 1.0;
    angle_check_ = options.max_normal_angle_deg < 180.0;
  }

  // Whether an iteration can gather its normal equations while associating,
  // without storing the pairs (no median over all pairs, a linear metric).
  bool Fused() const {
    return options_.median_rejection_factor == 0 &&
           (options_.metric == IcpMetric::kPointToPlane ||
            options_.metric == IcpMetric::kSymmetric);
  }

  // Associates and rejects into *pairs (one per sample); returns the number
  // of kept pairs.
  int Associate(const LevelInput& in, const Pose3d& T,
                std::vector<Pair>* pairs) const {
    const std::vector<Sample>& samples = *in.samples;
    pairs->resize(samples.size());
    const Eigen::Matrix3d R = T.RotationMatrix();
    const Vector3d t = T.translation();
    auto run = [&](const auto& target) {
      ParallelForBlocks(0, static_cast<int64_t>(samples.size()), kBlockSize,
                        options_.num_threads,
                        [&](int64_t begin, int64_t end, int64_t) {
                          for (int64_t i = begin; i < end; ++i) {
                            Match(in, samples[i], target, R, t, &(*pairs)[i]);
                          }
                        });
    };
    if (in.projective != nullptr) {
      run(*in.projective);
    } else {
      run(*in.target);
    }
    std::vector<double>& distances = distances_;
    distances.clear();
    for (const Pair& pair : *pairs) {
      if (pair.valid) distances.push_back(pair.distance);
    }
    if (options_.median_rejection_factor > 0 && !distances.empty()) {
      const size_t mid = distances.size() / 2;
      std::nth_element(distances.begin(), distances.begin() + mid,
                       distances.end());
      const double limit = options_.median_rejection_factor * distances[mid];
      int kept = 0;
      for (Pair& pair : *pairs) {
        if (pair.valid && pair.distance > limit) pair.valid = false;
        kept += pair.valid ? 1 : 0;
      }
      return kept;
    }
    return static_cast<int>(distances.size());
  }

  // Associates, rejects and sums the normal equations in one pass (Fused()),
  // symmetric rows already moved to the pairs' centre (*center).
  NormalEquations AssociateAndSum(const LevelInput& in, const Pose3d& T,
                                  Vector3d* center) const {
    const std::vector<Sample>& samples = *in.samples;
    const Eigen::Matrix3d R = T.RotationMatrix();
    const Vector3d t = T.translation();
    const bool symmetric = options_.metric == IcpMetric::kSymmetric;
    const double color_weight = options_.color_weight;
    auto run = [&](const auto& target) {
      return ParallelReduce(
          0, static_cast<int64_t>(samples.size()), kBlockSize,
          options_.num_threads, NormalEquations(),
          [&](int64_t begin, int64_t end) {
            NormalEquations part;
            Pair pair;
            for (int64_t i = begin; i < end; ++i) {
              if (Match(in, samples[i], target, R, t, &pair)) {
                AddPairRows(pair, symmetric, color_weight, &part);
              }
            }
            return part;
          },
          [](NormalEquations a, const NormalEquations& b) {
            a += b;
            return a;
          });
    };
    NormalEquations eq =
        in.projective != nullptr ? run(*in.projective) : run(*in.target);
    Symmetrize(&eq);
    *center = symmetric ? CenterSymmetric(&eq) : Vector3d::Zero();
    return eq;
  }

  static double Rms(const std::vector<Pair>& pairs, bool point_distance) {
    double sum = 0;
    int64_t n = 0;
    for (const Pair& pair : pairs) {
      if (!pair.valid) continue;
      const double r =
          point_distance ? pair.distance : (pair.p - pair.q).dot(pair.n_q);
      sum += r * r;
      ++n;
    }
    return n > 0 ? std::sqrt(sum / n) : 0.0;
  }

  // The increment of a linear metric from its normal equations.
  Pose3d Solve(const NormalEquations& eq, const Vector3d& center,
               IcpLevelSummary* summary) const {
    const Vector6d x = SolveTruncated(
        eq.H, eq.b, options_.degenerate_eigenvalue_ratio,
        &summary->eigenvalue_ratio, &summary->num_degenerate_directions);
    return options_.metric == IcpMetric::kSymmetric
               ? SymmetricIncrement(x, center)
               : IncrementFromTangent(x);
  }

  // One update from the current pairs; false when no step could be made.
  bool Step(const std::vector<Pair>& pairs, Pose3d* T, Pose3d* increment,
            IcpLevelSummary* summary) const {
    switch (options_.metric) {
      case IcpMetric::kPointToPoint: {
        std::vector<Vector3d> source, target;
        for (const Pair& pair : pairs) {
          if (!pair.valid) continue;
          source.push_back(pair.p);
          // Besl & McKay's closest point of the target *surface*: the foot
          // of p on the target's tangent plane at q.
          target.push_back(
              options_.point_to_point_on_surface
                  ? Vector3d(pair.p -
                             pair.n_q * (pair.p - pair.q).dot(pair.n_q))
                  : pair.q);
        }
        Similarity similarity;
        AlignmentStats stats;
        if (!AlignPoints(source, target, nullptr, false, &similarity, &stats))
          return false;
        summary->eigenvalue_ratio =
            std::isfinite(stats.condition) && stats.condition > 0
                ? 1.0 / stats.condition
                : 0.0;
        *increment = similarity.target_from_source;
        break;
      }
      case IcpMetric::kPointToPlane:
      case IcpMetric::kSymmetric: {
        NormalEquations eq =
            SumPairs(pairs, options_.metric == IcpMetric::kSymmetric,
                     options_.color_weight);
        Vector3d center = Vector3d::Zero();
        if (options_.metric == IcpMetric::kSymmetric) {
          center = CenterSymmetric(&eq);
        }
        *increment = Solve(eq, center, summary);
        break;
      }
      case IcpMetric::kPointToPlaneLm: {
        const Pose3d start = *T;
        Pose3d current = *T;
        std::vector<Pair>& work = lm_pairs_;
        work = pairs;
        double cost = PlaneCost(work, current);
        double lambda = options_.lm_initial_lambda;
        for (int step = 0; step < options_.lm_steps_per_iteration; ++step) {
          for (Pair& pair : work) {
            if (pair.valid) pair.p = current * pair.source_point;
          }
          const NormalEquations eq = SumPairs(work, false, 0.0);
          Matrix6d damped = eq.H;
          damped.diagonal() += lambda * eq.H.diagonal();
          const Vector6d x = SolveTruncated(
              damped, eq.b, options_.degenerate_eigenvalue_ratio,
              &summary->eigenvalue_ratio, &summary->num_degenerate_directions);
          const Pose3d candidate = Pose3d::Exp(x) * current;
          const double candidate_cost = PlaneCost(work, candidate);
          if (candidate_cost < cost) {
            current = candidate;
            cost = candidate_cost;
            lambda = std::max(lambda / 10.0, 1e-12);
            if (x.head<3>().norm() < options_.min_rotation_step &&
                x.tail<3>().norm() < options_.min_translation_step) {
              break;
            }
          } else {
            lambda *= 10.0;
          }
        }
        *increment = current * start.Inverse();
        break;
      }
    }
    return true;
  }

  // Runs up to in.max_iterations associations and updates.
  bool RunLevel(const LevelInput& in, Pose3d* T, IcpLevelSummary* summary,
                std::string* failure) const {
    std::vector<Pair>& pairs = pairs_;
    summary->num_samples = static_cast<int>(in.samples->size());
    for (int iteration = 0; iteration < in.max_iterations; ++iteration) {
      NormalEquations eq;
      Vector3d center = Vector3d::Zero();
      int inliers = 0;
      double rms = 0;
      if (Fused()) {
        eq = AssociateAndSum(in, *T, &center);
        inliers = static_cast<int>(eq.count);
        rms = inliers > 0 ? std::sqrt(eq.geometric_sq / inliers) : 0.0;
      } else {
        inliers = Associate(in, *T, &pairs);
        rms = Rms(pairs, PointDistance());
      }
      summary->iterations = iteration + 1;
      summary->num_inliers = inliers;
      if (iteration == 0) summary->initial_rms = rms;
      summary->final_rms = rms;
      if (inliers < options_.min_inliers) {
        std::ostringstream out;
        out << "level " << summary->level << " iteration " << iteration << ": "
            << inliers << " inlier pairs of " << summary->num_samples
            << " samples < icp.min_inliers = " << options_.min_inliers;
        *failure = out.str();
        return false;
      }
      Pose3d increment;
      if (Fused()) {
        increment = Solve(eq, center, summary);
      } else if (!Step(pairs, T, &increment, summary)) {
        summary->converged = true;  // degenerate: no further step possible
        return true;
      }
      *T = increment * *T;
      T->rotation().normalize();
      if (RotationAngle(increment) < options_.min_rotation_step &&
          increment.translation().norm() < options_.min_translation_step) {
        summary->converged = true;
        return true;
      }
    }
    return true;
  }

  // Final association at the result, for the summary.
  void Evaluate(const LevelInput& in, const Pose3d& T, int* inliers,
                double* rms) const {
    if (Fused()) {
      Vector3d center;
      const NormalEquations eq = AssociateAndSum(in, T, &center);
      *inliers = static_cast<int>(eq.count);
      *rms = eq.count > 0 ? std::sqrt(eq.geometric_sq / eq.count) : 0.0;
      return;
    }
    std::vector<Pair>& pairs = pairs_;
    *inliers = Associate(in, T, &pairs);
    *rms = Rms(pairs, PointDistance());
  }

 private:
  // Transforms a sample by (R, t), finds its partner and applies the
  // rejection tests; false (and pair->valid = false) when rejected.
  template <typename TargetType>
  bool Match(const LevelInput& in, const Sample& s, const TargetType& target,
             const Eigen::Matrix3d& R, const Vector3d& t, Pair* pair) const {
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
    if ((in.use_color || check_color_) && std::isfinite(s.intensity)) {
      double value;
      Vector3d gradient;
      if (target.Intensity(pair->p, &value, &gradient)) {
        const double diff = value - s.intensity;
        if (check_color_ && std::abs(diff) > options_.max_color_difference) {
          return false;
        }
        pair->has_color = in.use_color;
        pair->color_residual = diff;
        pair->color_gradient = gradient;
      }
    }
    pair->valid = true;
    return true;
  }

  // The normal equations of stored pairs (symmetric rows about the origin).
  NormalEquations SumPairs(const std::vector<Pair>& pairs, bool symmetric,
                           double color_weight) const {
    NormalEquations eq = ParallelReduce(
        0, static_cast<int64_t>(pairs.size()), kBlockSize, options_.num_threads,
        NormalEquations(),
        [&](int64_t begin, int64_t end) {
          NormalEquations part;
          for (int64_t i = begin; i < end; ++i) {
            if (pairs[i].valid) {
              AddPairRows(pairs[i], symmetric, color_weight, &part);
            }
          }
          return part;
        },
        [](NormalEquations a, const NormalEquations& b) {
          a += b;
          return a;
        });
    Symmetrize(&eq);
    return eq;
  }

  // Whether the residual is the distance to the partner point itself.
  bool PointDistance() const {
    return options_.metric == IcpMetric::kPointToPoint &&
           !options_.point_to_point_on_surface;
  }

  static double PlaneCost(const std::vector<Pair>& pairs, const Pose3d& T) {
    double cost = 0;
    for (const Pair& pair : pairs) {
      if (!pair.valid) continue;
      const double r = (T * pair.source_point - pair.q).dot(pair.n_q);
      cost += r * r;
    }
    return cost;
  }

  const IcpOptions& options_;
  double cos_max_angle_;
  bool check_color_;
  bool angle_check_;
  // Scratch reused by every iteration and level (one Aligner per call).
  mutable std::vector<Pair> pairs_;
  mutable std::vector<Pair> lm_pairs_;
  mutable std::vector<double> distances_;
};

// The valid points of a level with pixel positions and intensities.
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
      if (!IsFinite(vrow[u]) || !IsFinite(nrow[u])) continue;
      points->push_back(ToVector(vrow[u]));
      normals->push_back(ToVector(nrow[u]));
      if (pixels != nullptr) pixels->emplace_back(u, v);
      if (intensities != nullptr) {
        intensities->push_back(
            level.intensity.empty() ? kNaN : level.intensity.at<float>(v, u));
      }
    }
  }
}

// The samples of every valid point of a level, in pixel order.
void AllSamples(const IcpLevel& level, bool want_intensity,
                std::vector<Sample>* samples) {
  samples->clear();
  samples->reserve(level.vertices.total());
  const bool intensity = want_intensity && !level.intensity.empty();
  for (int v = 0; v < level.vertices.rows; ++v) {
    const cv::Vec3f* vrow = level.vertices.ptr<cv::Vec3f>(v);
    const cv::Vec3f* nrow = level.normals.ptr<cv::Vec3f>(v);
    const float* irow = intensity ? level.intensity.ptr<float>(v) : nullptr;
    for (int u = 0; u < level.vertices.cols; ++u) {
      if (!IsFinite(vrow[u]) || !IsFinite(nrow[u])) continue;
      Sample s;
      s.point = ToVector(vrow[u]);
      s.normal = ToVector(nrow[u]);
      if (irow != nullptr) s.intensity = irow[u];
      samples->push_back(s);
    }
  }
}

std::vector<Sample> MakeSamples(const std::vector<Vector3d>& points,
                                const std::vector<Vector3d>& normals,
                                const std::vector<double>* intensities,
                                const std::vector<int>& indices) {
  std::vector<Sample> samples;
  samples.reserve(indices.size());
  for (int i : indices) {
    Sample s;
    s.point = points[i];
    s.normal = normals[i];
    if (intensities != nullptr) s.intensity = (*intensities)[i];
    samples.push_back(s);
  }
  return samples;
}

void Finish(const Timer& timer, IcpSummary* summary) {
  summary->seconds = timer.ElapsedSeconds();
  std::ostringstream out;
  out << IcpTerminationName(summary->termination) << " after "
      << summary->total_iterations << " iterations";
  if (summary->usable()) {
    out << "; final RMS " << summary->final_rms * 1000.0 << " mm over "
        << summary->num_inliers << " inliers";
  }
  if (!summary->message.empty()) out << "; " << summary->message;
  summary->message = out.str();
}

}  // namespace

const char* IcpSamplingName(IcpSampling sampling) {
  return EnumToName(kIcpSamplingNames, sampling);
}

const char* IcpAssociationName(IcpAssociation association) {
  return EnumToName(kIcpAssociationNames, association);
}

const char* IcpMetricName(IcpMetric metric) {
  return EnumToName(kIcpMetricNames, metric);
}

const char* IcpTerminationName(IcpTermination termination) {
  switch (termination) {
    case IcpTermination::kConverged:
      return "converged";
    case IcpTermination::kMaxIterations:
      return "max_iterations";
    case IcpTermination::kTooFewInliers:
      return "too_few_inliers";
    case IcpTermination::kNoSamples:
      return "no_samples";
  }
  return "?";
}

bool IcpSamplingFromString(const std::string& name, IcpSampling* sampling) {
  return EnumFromName(kIcpSamplingNames, name, sampling);
}

bool IcpAssociationFromString(const std::string& name,
                              IcpAssociation* association) {
  return EnumFromName(kIcpAssociationNames, name, association);
}

bool IcpMetricFromString(const std::string& name, IcpMetric* metric) {
  return EnumFromName(kIcpMetricNames, name, metric);
}

bool IcpOptions::Validate(std::string* error, const std::string& prefix) const {
  if (num_levels < 1) {
    return ValidationError(error, Key(prefix, "num_levels"), num_levels,
                           "must be >= 1");
  }
  if (static_cast<int>(iterations_per_level.size()) != num_levels) {
    return ValidationError(error,
                           Key(prefix, "iterations_per_level") + ".size()",
                           iterations_per_level.size(),
                           "must equal " + Key(prefix, "num_levels") + " = " +
                               std::to_string(num_levels));
  }
  for (size_t i = 0; i < iterations_per_level.size(); ++i) {
    if (iterations_per_level[i] < 0) {
      return ValidationError(
          error,
          Key(prefix, "iterations_per_level") + "[" + std::to_string(i) + "]",
          iterations_per_level[i], "must be >= 0");
    }
  }
  if (num_samples <= 0) {
    return ValidationError(error, Key(prefix, "num_samples"), num_samples,
                           "must be > 0");
  }
  if (normal_space_bins <= 0) {
    return ValidationError(error, Key(prefix, "normal_space_bins"),
                           normal_space_bins, "must be > 0");
  }
  if (!(max_distance > 0)) {
    return ValidationError(error, Key(prefix, "max_distance"), max_distance,
                           "must be > 0");
  }
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg <= 180)) {
    return ValidationError(error, Key(prefix, "max_normal_angle_deg"),
                           max_normal_angle_deg, "must be in (0, 180]");
  }
  if (!(max_color_difference > 0)) {
    return ValidationError(error, Key(prefix, "max_color_difference"),
                           max_color_difference, "must be > 0 (>= 1 disables)");
  }
  if (border_pixels < 0) {
    return ValidationError(error, Key(prefix, "border_pixels"), border_pixels,
                           "must be >= 0");
  }
  if (!(median_rejection_factor == 0 || median_rejection_factor >= 1)) {
    return ValidationError(error, Key(prefix, "median_rejection_factor"),
                           median_rejection_factor, "must be 0 (off) or >= 1");
  }
  if (!(color_weight >= 0) || !std::isfinite(color_weight)) {
    return ValidationError(error, Key(prefix, "color_weight"), color_weight,
                           "must be >= 0");
  }
  if (color_weight > 0 && metric != IcpMetric::kPointToPlane &&
      metric != IcpMetric::kSymmetric) {
    return ValidationError(error, Key(prefix, "color_weight"), color_weight,
                           std::string("needs ") + Key(prefix, "metric") +
                               " point_to_plane or symmetric, not " +
                               IcpMetricName(metric));
  }
  if (color_weight > 0 && association != IcpAssociation::kProjective) {
    return ValidationError(error, Key(prefix, "color_weight"), color_weight,
                           std::string("needs ") + Key(prefix, "association") +
                               " projective, not " +
                               IcpAssociationName(association));
  }
  if (lm_steps_per_iteration < 1) {
    return ValidationError(error, Key(prefix, "lm_steps_per_iteration"),
                           lm_steps_per_iteration, "must be >= 1");
  }
  if (!(lm_initial_lambda > 0)) {
    return ValidationError(error, Key(prefix, "lm_initial_lambda"),
                           lm_initial_lambda, "must be > 0");
  }
  if (!(min_rotation_step >= 0)) {
    return ValidationError(error, Key(prefix, "min_rotation_step"),
                           min_rotation_step, "must be >= 0");
  }
  if (!(min_translation_step >= 0)) {
    return ValidationError(error, Key(prefix, "min_translation_step"),
                           min_translation_step, "must be >= 0");
  }
  if (!(degenerate_eigenvalue_ratio >= 0 && degenerate_eigenvalue_ratio < 1)) {
    return ValidationError(error, Key(prefix, "degenerate_eigenvalue_ratio"),
                           degenerate_eigenvalue_ratio, "must be in [0, 1)");
  }
  if (min_inliers < 3) {
    return ValidationError(error, Key(prefix, "min_inliers"), min_inliers,
                           "must be >= 3");
  }
  return true;
}

StatusOr<IcpFrame> BuildIcpFrame(const cv::Mat& depth, const cv::Mat& color,
                                 const CameraIntrinsics& camera, int num_levels,
                                 const cv::Mat& normals,
                                 double max_normal_depth_jump) {
  std::string error;
  if (!camera.Validate(&error)) return InvalidArgument("camera: " + error);
  if (num_levels < 1) {
    return InvalidArgument("num_levels = " + std::to_string(num_levels) +
                           "; must be >= 1");
  }
  if (depth.type() != CV_32FC1 || depth.cols != camera.width ||
      depth.rows != camera.height) {
    return InvalidArgument("depth must be CV_32FC1 of the camera's size " +
                           std::to_string(camera.width) + "x" +
                           std::to_string(camera.height));
  }
  if (!color.empty() &&
      (color.type() != CV_8UC3 || color.size() != depth.size()))
    return InvalidArgument("colour must be CV_8UC3 of the depth's size");
  if (!normals.empty() &&
      (normals.type() != CV_32FC3 || normals.size() != depth.size()))
    return InvalidArgument("normals must be CV_32FC3 of the depth's size");
  if ((camera.width % (1 << (num_levels - 1))) != 0 ||
      (camera.height % (1 << (num_levels - 1))) != 0) {
    return InvalidArgument("image size " + std::to_string(camera.width) + "x" +
                           std::to_string(camera.height) +
                           " does not halve into " +
                           std::to_string(num_levels) + " levels");
  }
  const CameraIntrinsics pinhole = camera.Undistorted();
  const std::vector<cv::Mat> depths = BuildPyramid(depth, num_levels, true);
  std::vector<cv::Mat> grays;
  if (!color.empty()) {
    cv::Mat gray8, gray;
    cv::cvtColor(color, gray8, cv::COLOR_BGR2GRAY);
    gray8.convertTo(gray, CV_32F, 1.0 / 255.0);
    grays = BuildPyramid(gray, num_levels, false);
  }
  IcpFrame frame;
  frame.levels.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    IcpLevel& level = frame.levels[l];
    level.camera =
        l == 0 ? pinhole : pinhole.Scaled(depths[l].cols, depths[l].rows);
    level.vertices = ComputeVertexMap(depths[l], level.camera);
    if (l == 0 && !normals.empty()) {
      level.normals = normals.clone();
      // Ray-cast normals mark misses with 0 or NaN: make them NaN.
      for (int v = 0; v < level.normals.rows; ++v) {
        cv::Vec3f* row = level.normals.ptr<cv::Vec3f>(v);
        const cv::Vec3f* vrow = level.vertices.ptr<cv::Vec3f>(v);
        for (int u = 0; u < level.normals.cols; ++u) {
          if (!IsFinite(row[u]) || row[u].dot(row[u]) < 0.25f ||
              !IsFinite(vrow[u])) {
            row[u] = cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
          }
        }
      }
    } else {
      level.normals = ComputeNormalMap(level.vertices, max_normal_depth_jump);
    }
    if (!grays.empty()) {
      level.intensity = grays[l];
      cv::Mat gx(grays[l].size(), CV_32F), gy(grays[l].size(), CV_32F);
      const float nan = std::numeric_limits<float>::quiet_NaN();
      const int w = grays[l].cols, h = grays[l].rows;
      for (int v = 0; v < h; ++v) {
        const float* row = grays[l].ptr<float>(v);
        float* gxr = gx.ptr<float>(v);
        float* gyr = gy.ptr<float>(v);
        for (int u = 0; u < w; ++u) {
          if (u == 0 || v == 0 || u == w - 1 || v == h - 1) {
            gxr[u] = gyr[u] = nan;
            continue;
          }
          gxr[u] = 0.5f * (row[u + 1] - row[u - 1]);
          gyr[u] = 0.5f * (grays[l].ptr<float>(v + 1)[u] -
                           grays[l].ptr<float>(v - 1)[u]);
        }
      }
      level.gradient_x = gx;
      level.gradient_y = gy;
    }
  }
  return frame;
}

IcpPointCloud PointCloudOf(const IcpLevel& level) {
  IcpPointCloud cloud;
  CollectLevel(level, &cloud.points, &cloud.normals, nullptr, nullptr);
  return cloud;
}

std::vector<int> SelectSamples(const std::vector<Vector3d>& points,
                               const std::vector<Vector3d>& normals,
                               const std::vector<Eigen::Vector2i>& pixels,
                               const IcpOptions& options) {
  CHECK_EQ(points.size(), normals.size());
  CHECK(pixels.empty() || pixels.size() == points.size());
  std::vector<int> candidates;
  candidates.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (IsFinite(points[i]) && IsFinite(normals[i])) {
      candidates.push_back(static_cast<int>(i));
    }
  }
  const int n = static_cast<int>(candidates.size());
  const int budget = options.num_samples;
  if (options.sampling == IcpSampling::kAll || n <= budget) return candidates;

  std::vector<int> chosen;
  switch (options.sampling) {
    case IcpSampling::kAll:
      break;
    case IcpSampling::kUniform: {
      if (!pixels.empty()) {
        const int stride = std::max(1, static_cast<int>(std::lround(std::sqrt(
                                           static_cast<double>(n) / budget))));
        for (int i : candidates) {
          if (pixels[i].x() % stride == 0 && pixels[i].y() % stride == 0) {
            chosen.push_back(i);
          }
        }
      } else {
        const double step = static_cast<double>(n) / budget;
        for (int k = 0; k < budget; ++k) {
          chosen.push_back(candidates[static_cast<int>(k * step)]);
        }
      }
      break;
    }
    case IcpSampling::kRandom: {
      std::mt19937 rng(options.random_seed);
      std::vector<int> pool = candidates;
      for (int k = 0; k < budget; ++k) {
        std::uniform_int_distribution<int> pick(k, n - 1);
        std::swap(pool[k], pool[pick(rng)]);
      }
      chosen.assign(pool.begin(), pool.begin() + budget);
      break;
    }
    case IcpSampling::kNormalSpace: {
      // Bins: polar angle in 2B, azimuth in 4B steps (B per quarter circle).
      const int B = options.normal_space_bins;
      std::vector<std::vector<int>> bins(2 * B * 4 * B);
      for (int i : candidates) {
        const Vector3d& nrm = normals[i];
        const double theta = std::acos(std::clamp(nrm.z(), -1.0, 1.0));
        const double phi = std::atan2(nrm.y(), nrm.x()) + M_PI;
        const int bt =
            std::min(2 * B - 1, static_cast<int>(theta / M_PI * 2 * B));
        const int bp =
            std::min(4 * B - 1, static_cast<int>(phi / (2 * M_PI) * 4 * B));
        bins[bt * 4 * B + bp].push_back(i);
      }
      std::mt19937 rng(options.random_seed);
      for (std::vector<int>& bin : bins)
        std::shuffle(bin.begin(), bin.end(), rng);
      std::vector<size_t> next(bins.size(), 0);
      while (static_cast<int>(chosen.size()) < budget) {
        for (size_t b = 0; b < bins.size(); ++b) {
          if (next[b] < bins[b].size() &&
              static_cast<int>(chosen.size()) < budget) {
            chosen.push_back(bins[b][next[b]++]);
          }
        }
      }
      break;
    }
    case IcpSampling::kStable: {
      Vector3d center = Vector3d::Zero();
      for (int i : candidates) center += points[i];
      center /= n;
      double scale = 0;
      for (int i : candidates) scale += (points[i] - center).norm();
      scale = std::max(scale / n, 1e-9);
      std::vector<Vector6d> v(n);
      for (int k = 0; k < n; ++k) {
        const int i = candidates[k];
        v[k].head<3>() = (points[i] - center).cross(normals[i]) / scale;
        v[k].tail<3>() = normals[i];
      }
      // Gelfand's greedy balances the samples' constraints over the
      // eigenvectors of the full covariance. With coupled constraints (a
      // groove's slanted normals feed x and z together) that basis lets a
      // direction starve, so here the basis is re-derived from the selected
      // samples' own covariance every round: each round adds the unselected
      // points that constrain its weakest direction most.
      Matrix6d C = Matrix6d::Zero();
      for (const Vector6d& vk : v) C += vk * vk.transpose();
      Matrix6d selected = 1e-9 * C;
      std::vector<char> taken(n, 0);
      const int rounds = std::min(budget, 32);
      std::vector<std::pair<double, int>> ranked(n);
      for (int round = 0; round < rounds; ++round) {
        const int want =
            budget * (round + 1) / rounds - static_cast<int>(chosen.size());
        if (want <= 0) continue;
        Eigen::SelfAdjointEigenSolver<Matrix6d> solver(selected);
        const Vector6d weakest = solver.eigenvectors().col(0);
        int m = 0;
        for (int k = 0; k < n; ++k) {
          if (!taken[k]) ranked[m++] = {-std::abs(v[k].dot(weakest)), k};
        }
        const int take = std::min(want, m);
        std::partial_sort(ranked.begin(), ranked.begin() + take,
                          ranked.begin() + m);
        for (int j = 0; j < take; ++j) {
          const int k = ranked[j].second;
          taken[k] = 1;
          selected += v[k] * v[k].transpose();
          chosen.push_back(candidates[k]);
        }
      }
      break;
    }
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

Matrix6d ConstraintCovariance(const std::vector<Vector3d>& points,
                              const std::vector<Vector3d>& normals,
                              const std::vector<int>& indices) {
  Matrix6d C = Matrix6d::Zero();
  Vector3d center = Vector3d::Zero();
  int64_t n = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!IsFinite(points[i]) || !IsFinite(normals[i])) continue;
    center += points[i];
    ++n;
  }
  if (n == 0) return C;
  center /= static_cast<double>(n);
  double scale = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!IsFinite(points[i]) || !IsFinite(normals[i])) continue;
    scale += (points[i] - center).norm();
  }
  scale = std::max(scale / n, 1e-9);
  for (int i : indices) {
    Vector6d v;
    v.head<3>() = (points[i] - center).cross(normals[i]) / scale;
    v.tail<3>() = normals[i];
    C += v * v.transpose();
  }
  return C;
}

StatusOr<IcpSummary> AlignFrames(const IcpFrame& source, const IcpFrame& target,
                                 const IcpOptions& options,
                                 Pose3d* target_from_source) {
  CHECK(target_from_source != nullptr);
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  const int num_levels = options.num_levels;
  if (static_cast<int>(source.levels.size()) != num_levels ||
      static_cast<int>(target.levels.size()) != num_levels) {
    return InvalidArgument(
        "frames have " + std::to_string(source.levels.size()) + " and " +
        std::to_string(target.levels.size()) +
        " levels; icp.num_levels = " + std::to_string(num_levels));
  }
  const bool use_color = options.color_weight > 0;
  if (use_color && (!source.has_intensity() || !target.has_intensity())) {
    return InvalidArgument("icp.color_weight > 0 needs colour in both frames");
  }
  Timer timer;
  Aligner aligner(options);
  IcpSummary summary;
  Pose3d T = *target_from_source;
  const bool want_intensity = use_color || options.max_color_difference < 1.0;

  auto prepare = [&](int l, std::vector<Sample>* samples,
                     std::unique_ptr<Target>* tgt,
                     std::unique_ptr<IcpPointCloud>* cloud) {
    if (options.sampling == IcpSampling::kAll) {
      // Every valid point: straight from the maps (SelectSamples' kAll).
      AllSamples(source.levels[l], want_intensity, samples);
    } else {
      std::vector<Vector3d> points, normals;
      std::vector<Eigen::Vector2i> pixels;
      std::vector<double> intensities;
      CollectLevel(source.levels[l], &points, &normals, &pixels,
                   want_intensity ? &intensities : nullptr);
      const std::vector<int> indices =
          SelectSamples(points, normals, pixels, options);
      *samples = MakeSamples(points, normals,
                             want_intensity ? &intensities : nullptr, indices);
    }
    if (options.association == IcpAssociation::kProjective) {
      *tgt = std::make_unique<ProjectiveTarget>(target.levels[l],
                                                options.border_pixels >> l);
    } else {
      *cloud = std::make_unique<IcpPointCloud>(PointCloudOf(target.levels[l]));
      if ((*cloud)->points.empty()) return false;
      *tgt = std::make_unique<NearestNeighborTarget>(**cloud);
    }
    return true;
  };

  bool level0_converged = false;
  for (int l = num_levels - 1; l >= 0; --l) {
    IcpLevelSummary level;
    level.level = l;
    level.width = source.levels[l].camera.width;
    level.height = source.levels[l].camera.height;
    std::vector<Sample> samples;
    std::unique_ptr<Target> tgt;
    std::unique_ptr<IcpPointCloud> cloud;
    const bool has_target = prepare(l, &samples, &tgt, &cloud);
    if (samples.empty() || !has_target) {
      summary.termination = IcpTermination::kNoSamples;
      summary.message = "level " + std::to_string(l) + ": no valid " +
                        (samples.empty() ? "source" : "target") + " point";
      summary.levels.push_back(level);
      Finish(timer, &summary);
      return summary;
    }
    const ProjectiveTarget* projective =
        options.association == IcpAssociation::kProjective
            ? static_cast<const ProjectiveTarget*>(tgt.get())
            : nullptr;
    const LevelInput input{&samples, tgt.get(), projective, use_color,
                           options.iterations_per_level[l]};
    std::string failure;
    const bool ok = aligner.RunLevel(input, &T, &level, &failure);
    summary.total_iterations += level.iterations;
    summary.levels.push_back(level);
    if (!ok) {
      summary.termination = IcpTermination::kTooFewInliers;
      summary.message = failure;
      Finish(timer, &summary);
      return summary;
    }
    if (l == 0) {
      level0_converged = level.converged;
      aligner.Evaluate(input, T, &summary.num_inliers, &summary.final_rms);
      if (summary.num_inliers < options.min_inliers) {
        summary.termination = IcpTermination::kTooFewInliers;
        summary.message =
            "final association: " + std::to_string(summary.num_inliers) +
            " inlier pairs < icp.min_inliers = " +
            std::to_string(options.min_inliers);
        Finish(timer, &summary);
        return summary;
      }
    }
  }
  summary.termination = level0_converged ? IcpTermination::kConverged
                                         : IcpTermination::kMaxIterations;
  *target_from_source = T;
  Finish(timer, &summary);
  return summary;
}

StatusOr<IcpSummary> AlignPointClouds(const IcpPointCloud& source,
                                      const IcpPointCloud& target,
                                      const IcpOptions& options,
                                      Pose3d* target_from_source) {
  CHECK(target_from_source != nullptr);
  IcpOptions one = options;
  one.num_levels = 1;
  one.iterations_per_level = {options.iterations_per_level.empty()
                                  ? 0
                                  : options.iterations_per_level[0]};
  one.association = IcpAssociation::kNearestNeighbor;
  one.color_weight = 0;
  std::string error;
  if (!one.Validate(&error)) return InvalidArgument(error);
  if (source.points.empty() || target.points.empty()) {
    return InvalidArgument("point clouds must not be empty");
  }
  if (source.normals.size() != source.points.size() ||
      target.normals.size() != target.points.size()) {
    return InvalidArgument("every point needs a normal");
  }
  Timer timer;
  Aligner aligner(one);
  IcpSummary summary;
  IcpLevelSummary level;
  const std::vector<int> indices =
      SelectSamples(source.points, source.normals, {}, one);
  const std::vector<Sample> samples =
      MakeSamples(source.points, source.normals, nullptr, indices);
  if (samples.empty()) {
    summary.termination = IcpTermination::kNoSamples;
    summary.message = "no valid source point";
    Finish(timer, &summary);
    return summary;
  }
  const NearestNeighborTarget tgt(target);
  const LevelInput input{&samples, &tgt, nullptr, false,
                         one.iterations_per_level[0]};
  Pose3d T = *target_from_source;
  std::string failure;
  const bool ok = aligner.RunLevel(input, &T, &level, &failure);
  summary.total_iterations = level.iterations;
  summary.levels.push_back(level);
  if (!ok) {
    summary.termination = IcpTermination::kTooFewInliers;
    summary.message = failure;
    Finish(timer, &summary);
    return summary;
  }
  aligner.Evaluate(input, T, &summary.num_inliers, &summary.final_rms);
  summary.termination = level.converged ? IcpTermination::kConverged
                                        : IcpTermination::kMaxIterations;
  *target_from_source = T;
  Finish(timer, &summary);
  return summary;
}

}  // namespace bundle
