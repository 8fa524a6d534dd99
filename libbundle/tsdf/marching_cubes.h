// Marching cubes (Lorensen & Cline 1987) over the allocated blocks of a
// TsdfVolume: the zero level set of the sdf as a coloured triangle mesh.
//
// Every cube between 8 neighbouring voxels (across block borders, through the
// neighbour blocks) whose corners all have weight >= min_weight is
// triangulated. The case table is derived from the cube's faces: on each face
// the inside corners (sdf < 0) are cut off separately, a rule that depends on
// the face alone, so neighbouring cubes agree and the mesh has no cracks.
// Vertices sit on voxel edges (linear interpolation of sdf) and are shared by
// every triangle that uses that edge, also across blocks. Vertex normals are
// the sdf gradient (central differences, interpolated along the edge) and
// point to the outside (sdf > 0); faces are counter-clockwise seen from
// outside. There is no cap on the number of triangles.
#ifndef LIBBUNDLE_TSDF_MARCHING_CUBES_H_
#define LIBBUNDLE_TSDF_MARCHING_CUBES_H_

#include <array>
#include <string>
#include <vector>

#include "libbundle/geometry/triangle_mesh.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"

namespace bundle {

struct MarchingCubesOptions {
  // Cubes with a corner below this weight (observations at 1 m, see
  // TsdfWeighting) are skipped; must be > 0 (weight 0 means unobserved).
  double min_weight = 0.5;
  // Cubes with a zero crossing between corners whose distances differ by
  // more than this many voxels are skipped (0 = off): a real surface
  // changes the projective distance by about a voxel per voxel (1 / cos of
  // the viewing angle), the jump from the far side of an object's
  // truncation band (< 0) to the free space seen past its silhouette (> 0)
  // by centimetres, and meshing it leaves a skirt behind every edge.
  // Measured on three hand-held synthetic sequences (150 frames, 640x480,
  // 1 cm voxels): mesh mean error 1.70 / 1.63 / 1.19 mm with 0, 0.76 /
  // 0.43 / 0.51 mm with 3 at the same completeness (2: 1-2 % less).
  double max_sdf_jump = 3.0;
  // Threads (<= 0: all). The mesh is identical for any thread count.
  int num_threads = 0;

  // Keys are named "mesh.<field>".
  bool Validate(std::string* error) const;
};

// The mesh of the volume's zero level set, in world coordinates, with vertex
// normals and colours. InvalidArgument when options are invalid;
// Cancelled("interrupted by SIGINT during marching cubes") when a signal
// arrives (interrupt.h), checked per 64 blocks.
StatusOr<TriangleMesh> ExtractMesh(const TsdfVolume& volume,
                                   const MarchingCubesOptions& options);

namespace internal {

// Triangles of one cube configuration: `inside_mask` bit c is set when corner
// c = x + 2y + 4z (x, y, z in {0, 1}) has sdf < 0. Entries are edge ids,
// three per triangle; edge 4a + b1 + 2 b2 runs along axis a from the corner
// with coordinate a = 0, at coordinate b1 on axis (a+1)%3 and b2 on (a+2)%3.
const std::vector<int>& MarchingCubesTriangles(int inside_mask);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_MARCHING_CUBES_H_
