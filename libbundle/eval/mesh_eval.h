// Surface accuracy and completeness of a reconstructed mesh against a
// ground-truth mesh (the measures of the ICL-NUIM / BundleFusion papers'
// surface evaluation).
//
//   accuracy:     for every estimated vertex, the distance to the nearest
//                 point on the ground-truth triangles (point-to-triangle);
//                 mean, median, RMS (ErrorStats::rmse), std, min, max, and
//                 `precision`, the fraction within `threshold`;
//   completeness: the ground-truth surface is sampled uniformly (about one
//                 point per sample_spacing^2 of area, deterministic); for each
//                 sample, the distance to the nearest point on the estimate
//                 (its triangles, or its vertices when it has no faces);
//                 `completeness` is the fraction within `threshold`;
//   f_score:      2 P C / (P + C).
// Both meshes must be in the same frame and unit (metres); EvaluateMesh does
// no alignment. An estimate in its own frame (bundlekit's and most systems'
// world is their first camera) is mapped into the ground truth's by
// AlignMesh with the alignment of the trajectory's views
// (AteResult::gt_from_est_views).
#ifndef LIBBUNDLE_EVAL_MESH_EVAL_H_
#define LIBBUNDLE_EVAL_MESH_EVAL_H_

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/geometry/alignment.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/triangle_mesh.h"
#include "libbundle/util/status.h"

namespace bundle {

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
// Detection, 5.1.5); degenerate triangles (segments, points) are handled.
Vector3d ClosestPointOnTriangle(const Vector3d& p, const Vector3d& a,
                                const Vector3d& b, const Vector3d& c);

// Nearest-point queries against a set of triangles through a bounding-volume
// hierarchy (median split on the longest axis, 4 triangles per leaf). A mesh
// without faces is indexed as its vertices. Immutable after construction;
// queries are thread-safe.
class TriangleDistanceIndex {
 public:
  explicit TriangleDistanceIndex(const TriangleMesh& mesh);

  bool empty() const { return triangles_.empty(); }
  // Distance from p to the nearest triangle (infinity when empty); the
  // nearest point goes to *closest when given.
  double Distance(const Vector3d& p, Vector3d* closest = nullptr) const;

 private:
  struct Triangle {
    Vector3d a, b, c;
  };
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children; -1 for a leaf
    int begin = 0, end = 0;     // leaf: range in order_
  };
  int Build(int begin, int end, const std::vector<Vector3d>& centroids);

  std::vector<Triangle> triangles_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

struct MeshEvalOptions {
  // Distance within which a point counts as matched, metres.
  double threshold = 0.05;
  // Ground-truth surface sampling: about one sample per sample_spacing^2,
  // metres; the spacing grows if that would exceed max_samples.
  double sample_spacing = 0.01;
  int max_samples = 2000000;
  // Threads for the distance queries; <= 0 means all.
  int num_threads = 0;

  bool Validate(std::string* error) const;
};

struct MeshEvalResult {
  ErrorStats accuracy;   // estimated vertex -> GT surface, metres
  double precision = 0;  // fraction of estimated vertices within threshold
  ErrorStats completeness_distance;  // GT sample -> estimate, metres
  double completeness = 0;           // fraction of GT samples within threshold
  double f_score = 0;
  size_t num_gt_samples = 0;
  double threshold = 0;  // metres, as used
};

// InvalidArgument for bad options; DataError when the estimate has no
// vertices or the ground truth no faces (or zero area).
StatusOr<MeshEvalResult> EvaluateMesh(
    const TriangleMesh& estimate, const TriangleMesh& ground_truth,
    const MeshEvalOptions& options = MeshEvalOptions());

// `mesh` mapped by target_from_source: vertices scaled, rotated and moved,
// normals rotated; faces and colours unchanged.
TriangleMesh AlignMesh(const TriangleMesh& mesh,
                       const Similarity& target_from_source);

// The deterministic uniform samples of a mesh's surface EvaluateMesh uses.
std::vector<Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing,
                                    int max_samples);

}  // namespace bundle

#endif  // LIBBUNDLE_EVAL_MESH_EVAL_H_
