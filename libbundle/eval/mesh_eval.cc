#include "libbundle/eval/mesh_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

Vector3d ClosestPointOnSegment(const Vector3d& p, const Vector3d& a,
                               const Vector3d& b) {
  const Vector3d ab = b - a;
  const double length_sq = ab.squaredNorm();
  if (!(length_sq > 0)) return a;
  const double t = std::clamp((p - a).dot(ab) / length_sq, 0.0, 1.0);
  return a + t * ab;
}

constexpr int kLeafSize = 4;

// Uniform double in [0, 1) from 53 random bits (the same on every platform).
double Uniform(std::mt19937_64* rng) {
  return static_cast<double>((*rng)() >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace

Vector3d ClosestPointOnTriangle(const Vector3d& p, const Vector3d& a,
                                const Vector3d& b, const Vector3d& c) {
  const Vector3d ab = b - a;
  const Vector3d ac = c - a;
  const double cross_sq = ab.cross(ac).squaredNorm();
  if (!(cross_sq > 1e-24 * ab.squaredNorm() * ac.squaredNorm()) ||
      !(cross_sq > 0)) {
    // Degenerate: the nearest of the three edges.
    const Vector3d candidates[3] = {ClosestPointOnSegment(p, a, b),
                                    ClosestPointOnSegment(p, b, c),
                                    ClosestPointOnSegment(p, a, c)};
    Vector3d best = candidates[0];
    for (const Vector3d& q : candidates) {
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  const Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

TriangleDistanceIndex::TriangleDistanceIndex(const TriangleMesh& mesh) {
  auto vertex = [&](int i) { return mesh.vertices[i].cast<double>(); };
  if (mesh.faces.empty()) {
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Vector3d v = vertex(static_cast<int>(i));
      triangles_.push_back({v, v, v});
    }
  } else {
    for (const Vector3i& face : mesh.faces) {
      triangles_.push_back({vertex(face[0]), vertex(face[1]), vertex(face[2])});
    }
  }
  if (triangles_.empty()) return;
  std::vector<Vector3d> centroids(triangles_.size());
  order_.resize(triangles_.size());
  for (size_t i = 0; i < triangles_.size(); ++i) {
    const Triangle& t = triangles_[i];
    centroids[i] = (t.a + t.b + t.c) / 3.0;
    order_[i] = static_cast<int>(i);
  }
  nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
  Build(0, static_cast<int>(triangles_.size()), centroids);
}

int TriangleDistanceIndex::Build(int begin, int end,
                                 const std::vector<Vector3d>& centroids) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;
  Eigen::AlignedBox3d centroid_box;
  for (int k = begin; k < end; ++k) {
    const Triangle& t = triangles_[order_[k]];
    box.extend(t.a);
    box.extend(t.b);
    box.extend(t.c);
    centroid_box.extend(centroids[order_[k]]);
  }
  nodes_[index].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[index].begin = begin;
    nodes_[index].end = end;
    return index;
  }
  int axis = 0;
  centroid_box.sizes().maxCoeff(&axis);
  const int middle = begin + (end - begin) / 2;
  std::nth_element(
      order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
      [&](int i, int j) { return centroids[i][axis] < centroids[j][axis]; });
  const int left = Build(begin, middle, centroids);
  const int right = Build(middle, end, centroids);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

double TriangleDistanceIndex::Distance(const Vector3d& p,
                                       Vector3d* closest) const {
  double best_sq = std::numeric_limits<double>::infinity();
  Vector3d best_point = p;
  if (nodes_.empty()) return best_sq;
  int stack[128];
  int size = 0;
  stack[size++] = 0;
  while (size > 0) {
    const Node& node = nodes_[stack[--size]];
    if (node.box.squaredExteriorDistance(p) >= best_sq) continue;
    if (node.left < 0) {
      for (int k = node.begin; k < node.end; ++k) {
        const Triangle& t = triangles_[order_[k]];
        const Vector3d q = ClosestPointOnTriangle(p, t.a, t.b, t.c);
        const double d_sq = (q - p).squaredNorm();
        if (d_sq < best_sq) {
          best_sq = d_sq;
          best_point = q;
        }
      }
      continue;
    }
    const double d_left = nodes_[node.left].box.squaredExteriorDistance(p);
    const double d_right = nodes_[node.right].box.squaredExteriorDistance(p);
    // Push the farther child first so the nearer one is searched first.
    if (d_left < d_right) {
      stack[size++] = node.right;
      stack[size++] = node.left;
    } else {
      stack[size++] = node.left;
      stack[size++] = node.right;
    }
  }
  if (closest != nullptr) *closest = best_point;
  return std::sqrt(best_sq);
}

bool MeshEvalOptions::Validate(std::string* error) const {
  if (!(threshold > 0) || !std::isfinite(threshold)) {
    *error =
        "mesh_eval.threshold = " + FormatDouble(threshold) + "; must be > 0";
    return false;
  }
  if (!(sample_spacing > 0) || !std::isfinite(sample_spacing)) {
    *error = "mesh_eval.sample_spacing = " + FormatDouble(sample_spacing) +
             "; must be > 0";
    return false;
  }
  if (max_samples < 1) {
    *error = "mesh_eval.max_samples = " + std::to_string(max_samples) +
             "; must be >= 1";
    return false;
  }
  return true;
}

std::vector<Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing,
                                    int max_samples) {
  std::vector<double> areas(mesh.faces.size());
  double total = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Vector3d a = mesh.vertices[mesh.faces[f][0]].cast<double>();
    const Vector3d b = mesh.vertices[mesh.faces[f][1]].cast<double>();
    const Vector3d c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    areas[f] = 0.5 * (b - a).cross(c - a).norm();
    total += areas[f];
  }
  std::vector<Vector3d> samples;
  if (!(total > 0)) return samples;
  double density = 1.0 / (spacing * spacing);  // samples per m^2
  density = std::min(density, max_samples / total);
  std::mt19937_64 rng(20170101);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const double expected = areas[f] * density;
    int count = static_cast<int>(std::floor(expected));
    if (Uniform(&rng) < expected - count) ++count;
    const Vector3d a = mesh.vertices[mesh.faces[f][0]].cast<double>();
    const Vector3d b = mesh.vertices[mesh.faces[f][1]].cast<double>();
    const Vector3d c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    for (int k = 0; k < count; ++k) {
      const double r1 = std::sqrt(Uniform(&rng));
      const double r2 = Uniform(&rng);
      samples.push_back((1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c);
    }
  }
  return samples;
}

TriangleMesh AlignMesh(const TriangleMesh& mesh,
                       const Similarity& target_from_source) {
  TriangleMesh aligned = mesh;
  for (Vector3f& v : aligned.vertices) {
    v = target_from_source.Apply(v.cast<double>()).cast<float>();
  }
  const Eigen::Quaternionf rotation =
      target_from_source.target_from_source.rotation().cast<float>();
  for (Vector3f& n : aligned.normals) n = rotation * n;
  return aligned;
}

StatusOr<MeshEvalResult> EvaluateMesh(const TriangleMesh& estimate,
                                      const TriangleMesh& ground_truth,
                                      const MeshEvalOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  if (estimate.vertices.empty()) {
    return DataError("the estimated mesh has no vertices");
  }
  if (ground_truth.faces.empty()) {
    return DataError("the ground-truth mesh has no faces");
  }
  const std::vector<Vector3d> samples =
      SampleSurface(ground_truth, options.sample_spacing, options.max_samples);
  if (samples.empty()) {
    return DataError("the ground-truth mesh has zero surface area");
  }
  const TriangleDistanceIndex gt_index(ground_truth);
  const TriangleDistanceIndex est_index(estimate);

  std::vector<double> accuracy(estimate.vertices.size());
  ParallelFor(0, static_cast<int64_t>(accuracy.size()), options.num_threads,
              [&](int64_t i) {
                accuracy[i] =
                    gt_index.Distance(estimate.vertices[i].cast<double>());
              });
  std::vector<double> completeness(samples.size());
  ParallelFor(
      0, static_cast<int64_t>(samples.size()), options.num_threads,
      [&](int64_t i) { completeness[i] = est_index.Distance(samples[i]); });

  MeshEvalResult result;
  result.threshold = options.threshold;
  result.num_gt_samples = samples.size();
  result.accuracy = ComputeErrorStats(accuracy);
  result.completeness_distance = ComputeErrorStats(completeness);
  auto fraction_within = [&](const std::vector<double>& d) {
    size_t within = 0;
    for (double v : d) within += v <= options.threshold ? 1 : 0;
    return static_cast<double>(within) / static_cast<double>(d.size());
  };
  result.precision = fraction_within(accuracy);
  result.completeness = fraction_within(completeness);
  const double sum = result.precision + result.completeness;
  result.f_score =
      sum > 0 ? 2 * result.precision * result.completeness / sum : 0.0;
  return result;
}

}  // namespace bundle
