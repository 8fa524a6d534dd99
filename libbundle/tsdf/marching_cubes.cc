#include "libbundle/tsdf/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"

namespace bundle {
namespace internal {
namespace {

int CornerAt(const Vector3i& p) { return p.x() + 2 * p.y() + 4 * p.z(); }

Vector3i CornerCoords(int corner) {
  return Vector3i(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
}

// The edge joining two corners that differ in exactly one coordinate.
int EdgeBetween(int corner_a, int corner_b) {
  const Vector3i a = CornerCoords(corner_a);
  const Vector3i b = CornerCoords(corner_b);
  int axis = 0;
  while (a[axis] == b[axis]) ++axis;
  return 4 * axis + a[(axis + 1) % 3] + 2 * a[(axis + 2) % 3];
}

// Whether two cube edges lie on a common face. Edge 4a + b1 + 2 b2 lies on
// the faces (axis (a+1)%3, side b1) and (axis (a+2)%3, side b2).
bool ShareFace(int edge_a, int edge_b) {
  auto faces = [](int edge) {
    const int axis = edge / 4;
    return std::array<int, 2>{2 * ((axis + 1) % 3) + (edge & 1),
                              2 * ((axis + 2) % 3) + ((edge >> 1) & 1)};
  };
  for (int fa : faces(edge_a)) {
    for (int fb : faces(edge_b)) {
      if (fa == fb) return true;
    }
  }
  return false;
}

// Triangulates a contour loop by cutting ears whose new diagonal does not
// join two points of one cube face: such a segment could also be a diagonal
// in the neighbouring cube and then four triangles would share it.
bool TriangulateLoop(const std::vector<int>& loop, std::vector<int>* out) {
  const size_t n = loop.size();
  if (n == 3) {
    out->insert(out->end(), loop.begin(), loop.end());
    return true;
  }
  for (size_t i = 0; i < n; ++i) {
    const int a = loop[i];
    const int b = loop[(i + 1) % n];
    const int c = loop[(i + 2) % n];
    if (ShareFace(a, c)) continue;
    std::vector<int> rest;
    for (size_t j = 0; j < n; ++j) {
      if (j != (i + 1) % n) rest.push_back(loop[j]);
    }
    std::vector<int> triangles = {a, b, c};
    if (TriangulateLoop(rest, &triangles)) {
      out->insert(out->end(), triangles.begin(), triangles.end());
      return true;
    }
  }
  return false;
}

// Traces the contour over the cube's faces and triangulates each loop.
std::vector<int> TrianglesOfCase(int inside_mask) {
  auto inside = [&](int corner) { return (inside_mask >> corner) & 1; };
  std::array<int, 12> next;
  next.fill(-1);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      // Corners counter-clockwise seen from outside the cube (e_u x e_v is
      // +e_axis, so the (u, v) square is reversed on the side-0 face).
      static const int kSquare[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      std::array<int, 4> corners;
      for (int i = 0; i < 4; ++i) {
        const int k = side == 1 ? i : (4 - i) % 4;
        Vector3i p;
        p[axis] = side;
        p[u] = kSquare[k][0];
        p[v] = kSquare[k][1];
        corners[i] = CornerAt(p);
      }
      // Going round the face, each entry into the inside is joined to the
      // next exit: every inside corner is cut off on its own.
      for (int i = 0; i < 4; ++i) {
        const int a = corners[i];
        const int b = corners[(i + 1) % 4];
        if (inside(a) || !inside(b)) continue;
        for (int j = 1; j < 4; ++j) {
          const int c = corners[(i + j) % 4];
          const int d = corners[(i + j + 1) % 4];
          if (inside(c) && !inside(d)) {
            next[EdgeBetween(a, b)] = EdgeBetween(c, d);
            break;
          }
        }
      }
    }
  }
  std::vector<int> triangles;
  std::array<bool, 12> visited{};
  for (int start = 0; start < 12; ++start) {
    if (next[start] < 0 || visited[start]) continue;
    std::vector<int> loop;
    for (int e = start; !visited[e]; e = next[e]) {
      CHECK_GE(next[e], 0);
      visited[e] = true;
      loop.push_back(e);
    }
    CHECK(TriangulateLoop(loop, &triangles))
        << "no face-safe triangulation for case " << inside_mask;
  }
  return triangles;
}

}  // namespace

const std::vector<int>& MarchingCubesTriangles(int inside_mask) {
  // Built once, immutable afterwards (thread-safe static initialisation).
  static const std::vector<std::vector<int>> kTable = [] {
    std::vector<std::vector<int>> table(256);
    for (int mask = 0; mask < 256; ++mask) table[mask] = TrianglesOfCase(mask);
    return table;
  }();
  return kTable[inside_mask];
}

}  // namespace internal

namespace {

constexpr int kPad = kTsdfBlockSize + 3;  // voxels -1 .. 9 of a block

struct Sample {
  float sdf = 0.0f;
  float weight = 0.0f;  // 0: missing or unobserved
  Vector3f color = Vector3f::Zero();
};

struct BlockMesh {
  std::vector<uint64_t> keys;  // global edge key of each vertex
  std::vector<bool> shared;    // may also be produced by another block
  std::vector<Vector3f> vertices;
  std::vector<Vector3f> normals;
  std::vector<Vector3ub> colors;
  std::vector<Vector3i> faces;  // local vertex indices
};

// Global edge id: low corner voxel coordinates (20 bits each, offset) and axis.
uint64_t EdgeKey(const Vector3i& voxel, int axis) {
  constexpr int64_t kOffset = int64_t{1} << 19;
  const uint64_t x = static_cast<uint64_t>(voxel.x() + kOffset);
  const uint64_t y = static_cast<uint64_t>(voxel.y() + kOffset);
  const uint64_t z = static_cast<uint64_t>(voxel.z() + kOffset);
  return (x << 42) | (y << 22) | (z << 2) | static_cast<uint64_t>(axis);
}

bool InKeyRange(const Vector3i& block_index) {
  constexpr int kLimit = (1 << 19) / kTsdfBlockSize - 2;
  return block_index.cwiseAbs().maxCoeff() < kLimit;
}

// Whether some cube of the block can have corners of both signs: cube
// corners lie in voxels 0..8 of the block, i.e. in the block and its 7
// neighbours towards +x, +y, +z.
bool MayHaveSurface(const TsdfVolume& volume, const TsdfBlock& block,
                    float min_weight) {
  bool negative = false;
  bool positive = false;
  auto visit = [&](const TsdfVoxel& voxel) {
    if (voxel.weight <= 0.0f || voxel.weight < min_weight) return;
    (voxel.sdf < 0.0f ? negative : positive) = true;
  };
  for (const TsdfVoxel& voxel : block.voxels) visit(voxel);
  if (negative && positive) return true;
  if (!negative && !positive) {
    // No valid voxel here: every cube has an invalid corner.
    return false;
  }
  for (int c = 1; c < 8; ++c) {
    const Vector3i offset(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const TsdfBlock* neighbour = volume.FindBlock(block.index + offset);
    if (neighbour == nullptr) continue;
    const Vector3i hi = (Vector3i::Ones() - offset) * (kTsdfBlockSize - 1);
    for (int z = 0; z <= hi.z(); ++z) {
      for (int y = 0; y <= hi.y(); ++y) {
        for (int x = 0; x <= hi.x(); ++x) {
          visit(neighbour->voxels[TsdfBlock::LinearIndex(x, y, z)]);
        }
      }
    }
    if (negative && positive) return true;
  }
  return false;
}

// Scratch reused across the blocks one task meshes.
struct Scratch {
  std::vector<Sample> grid = std::vector<Sample>(kPad * kPad * kPad);
  std::vector<int> edge_vertex;
};

void MeshBlock(const TsdfVolume& volume, const TsdfBlock& block,
               float min_weight, float max_sdf_jump, Scratch* scratch,
               BlockMesh* out) {
  if (!MayHaveSurface(volume, block, min_weight)) return;
  // Padded copy of the block and the faces of its 26 neighbours.
  std::vector<Sample>& grid = scratch->grid;
  for (Sample& sample : grid) sample.weight = 0.0f;
  auto at = [&](int x, int y, int z) -> Sample& {
    return grid[(x + 1) + kPad * ((y + 1) + kPad * (z + 1))];
  };
  for (int bz = -1; bz <= 1; ++bz) {
    for (int by = -1; by <= 1; ++by) {
      for (int bx = -1; bx <= 1; ++bx) {
        const Vector3i offset(bx, by, bz);
        const TsdfBlock* source = offset == Vector3i::Zero()
                                      ? &block
                                      : volume.FindBlock(block.index + offset);
        if (source == nullptr) continue;
        // Local range of this block that lies in [-1, 9] of ours.
        Vector3i lo, hi;
        for (int a = 0; a < 3; ++a) {
          lo[a] = offset[a] < 0 ? kTsdfBlockSize - 1 : 0;
          hi[a] = offset[a] < 0   ? kTsdfBlockSize - 1
                  : offset[a] > 0 ? 1
                                  : kTsdfBlockSize - 1;
        }
        for (int z = lo.z(); z <= hi.z(); ++z) {
          for (int y = lo.y(); y <= hi.y(); ++y) {
            for (int x = lo.x(); x <= hi.x(); ++x) {
              const TsdfVoxel& voxel =
                  source->voxels[TsdfBlock::LinearIndex(x, y, z)];
              Sample& sample =
                  at(x + kTsdfBlockSize * bx, y + kTsdfBlockSize * by,
                     z + kTsdfBlockSize * bz);
              sample.sdf = voxel.sdf;
              sample.weight = voxel.weight;
              sample.color = voxel.color;
            }
          }
        }
      }
    }
  }

  auto gradient_at = [&](const Vector3i& p) {
    Vector3f g;
    const float center = at(p.x(), p.y(), p.z()).sdf;
    for (int a = 0; a < 3; ++a) {
      Vector3i plus = p;
      Vector3i minus = p;
      ++plus[a];
      --minus[a];
      const Sample& sp = at(plus.x(), plus.y(), plus.z());
      const Sample& sm = at(minus.x(), minus.y(), minus.z());
      if (sp.weight > 0.0f && sm.weight > 0.0f) {
        g[a] = 0.5f * (sp.sdf - sm.sdf);
      } else if (sp.weight > 0.0f) {
        g[a] = sp.sdf - center;
      } else if (sm.weight > 0.0f) {
        g[a] = center - sm.sdf;
      } else {
        g[a] = 0.0f;
      }
    }
    return g;
  };

  const float voxel_size = static_cast<float>(volume.voxel_size());
  const float max_step = max_sdf_jump * voxel_size;
  const Vector3i block_origin = kTsdfBlockSize * block.index;
  // Local vertex of each edge: low corner (0..8)^3 times axis.
  constexpr int kEdgeSide = kTsdfBlockSize + 1;
  std::vector<int>& edge_vertex = scratch->edge_vertex;
  edge_vertex.assign(kEdgeSide * kEdgeSide * kEdgeSide * 3, -1);
  auto valid = [&](const Sample& s) {
    return s.weight > 0.0f && s.weight >= min_weight;
  };
  // The cube's largest |sdf| step along an edge with a sign change.
  auto largest_crossing_step = [&](int x, int y, int z) {
    float step = 0.0f;
    for (int c = 0; c < 8; ++c) {
      const Sample& s0 = at(x + (c & 1), y + ((c >> 1) & 1), z + (c >> 2));
      for (int axis = 0; axis < 3; ++axis) {
        if ((c >> axis) & 1) continue;
        const int d = c | (1 << axis);
        const Sample& s1 = at(x + (d & 1), y + ((d >> 1) & 1), z + (d >> 2));
        if ((s0.sdf < 0.0f) != (s1.sdf < 0.0f)) {
          step = std::max(step, std::abs(s1.sdf - s0.sdf));
        }
      }
    }
    return step;
  };

  for (int z = 0; z < kTsdfBlockSize; ++z) {
    for (int y = 0; y < kTsdfBlockSize; ++y) {
      for (int x = 0; x < kTsdfBlockSize; ++x) {
        int mask = 0;
        bool complete = true;
        for (int c = 0; c < 8 && complete; ++c) {
          const Sample& s = at(x + (c & 1), y + ((c >> 1) & 1), z + (c >> 2));
          complete = valid(s);
          if (s.sdf < 0.0f) mask |= 1 << c;
        }
        if (!complete || mask == 0 || mask == 255) continue;
        if (max_step > 0.0f && largest_crossing_step(x, y, z) > max_step) {
          continue;
        }
        const std::vector<int>& triangles =
            internal::MarchingCubesTriangles(mask);
        int corner_vertex[3];
        for (size_t t = 0; t < triangles.size(); ++t) {
          const int edge = triangles[t];
          const int axis = edge / 4;
          Vector3i low(x, y, z);
          low[(axis + 1) % 3] += edge & 1;
          low[(axis + 2) % 3] += (edge >> 1) & 1;
          const int slot =
              ((low.x() + kEdgeSide * (low.y() + kEdgeSide * low.z())) * 3) +
              axis;
          int index = edge_vertex[slot];
          if (index < 0) {
            Vector3i high = low;
            ++high[axis];
            const Sample& s0 = at(low.x(), low.y(), low.z());
            const Sample& s1 = at(high.x(), high.y(), high.z());
            const float f = s0.sdf / (s0.sdf - s1.sdf);
            Vector3f position = voxel_size * (block_origin + low).cast<float>();
            position[axis] += f * voxel_size;
            Vector3f normal =
                (1.0f - f) * gradient_at(low) + f * gradient_at(high);
            const float norm = normal.norm();
            if (norm > 0.0f) {
              normal /= norm;
            } else {
              normal = Vector3f::Zero();
              normal[axis] = s1.sdf > s0.sdf ? 1.0f : -1.0f;
            }
            const Vector3f color = (1.0f - f) * s0.color + f * s1.color;
            Vector3ub rgb;
            for (int a = 0; a < 3; ++a) {
              rgb[a] = static_cast<uint8_t>(
                  std::lround(std::min(255.0f, std::max(0.0f, color[a]))));
            }
            index = static_cast<int>(out->vertices.size());
            edge_vertex[slot] = index;
            out->keys.push_back(EdgeKey(block_origin + low, axis));
            bool on_border = false;
            for (int a = 0; a < 3; ++a) {
              if (a != axis && (low[a] == 0 || low[a] == kTsdfBlockSize)) {
                on_border = true;
              }
            }
            out->shared.push_back(on_border);
            out->vertices.push_back(position);
            out->normals.push_back(normal);
            out->colors.push_back(rgb);
          }
          corner_vertex[t % 3] = index;
          if (t % 3 == 2) {
            out->faces.emplace_back(corner_vertex[0], corner_vertex[1],
                                    corner_vertex[2]);
          }
        }
      }
    }
  }
}

}  // namespace

bool MarchingCubesOptions::Validate(std::string* error) const {
  if (!(min_weight > 0.0) || !std::isfinite(min_weight)) {
    if (error != nullptr) {
      std::ostringstream out;
      out << "mesh.min_weight = " << min_weight << "; must be > 0";
      *error = out.str();
    }
    return false;
  }
  if (!(max_sdf_jump >= 0.0) || !std::isfinite(max_sdf_jump)) {
    if (error != nullptr) {
      std::ostringstream out;
      out << "mesh.max_sdf_jump = " << max_sdf_jump << "; must be >= 0";
      *error = out.str();
    }
    return false;
  }
  return true;
}

StatusOr<TriangleMesh> ExtractMesh(const TsdfVolume& volume,
                                   const MarchingCubesOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument(error);
  const int64_t num_blocks = volume.num_blocks();
  for (int64_t b = 0; b < num_blocks; ++b) {
    if (!InKeyRange(volume.block(b).index)) {
      std::ostringstream out;
      out << "marching cubes: block (" << volume.block(b).index.transpose()
          << ") is too far from the origin for the mesh's edge keys";
      return InvalidArgument(out.str());
    }
  }
  std::vector<BlockMesh> parts(num_blocks);
  const float min_weight = static_cast<float>(options.min_weight);
  const float max_sdf_jump = static_cast<float>(options.max_sdf_jump);
  ParallelForBlocks(0, num_blocks, /*block_size=*/64, options.num_threads,
                    [&](int64_t begin, int64_t end, int64_t) {
                      if (InterruptSignal() != 0) return;  // see below
                      Scratch scratch;
                      for (int64_t b = begin; b < end; ++b) {
                        MeshBlock(volume, volume.block(b), min_weight,
                                  max_sdf_jump, &scratch, &parts[b]);
                      }
                    });
  BUNDLE_RETURN_IF_ERROR(CheckInterrupt("during marching cubes"));

  // Weld in block order: the first block that produces an edge's vertex
  // places it; every block computes it from the same two voxels.
  TriangleMesh mesh;
  size_t num_vertices = 0;
  size_t num_faces = 0;
  for (const BlockMesh& part : parts) {
    num_vertices += part.vertices.size();
    num_faces += part.faces.size();
  }
  mesh.vertices.reserve(num_vertices);
  mesh.normals.reserve(num_vertices);
  mesh.colors.reserve(num_vertices);
  mesh.faces.reserve(num_faces);
  std::unordered_map<uint64_t, int> shared_vertices;
  std::vector<int> remap;
  for (const BlockMesh& part : parts) {
    remap.resize(part.vertices.size());
    for (size_t i = 0; i < part.vertices.size(); ++i) {
      if (part.shared[i]) {
        const auto it = shared_vertices.find(part.keys[i]);
        if (it != shared_vertices.end()) {
          remap[i] = it->second;
          continue;
        }
        shared_vertices.emplace(part.keys[i],
                                static_cast<int>(mesh.vertices.size()));
      }
      remap[i] = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(part.vertices[i]);
      mesh.normals.push_back(part.normals[i]);
      mesh.colors.push_back(part.colors[i]);
    }
    for (const Vector3i& face : part.faces) {
      mesh.faces.emplace_back(remap[face[0]], remap[face[1]], remap[face[2]]);
    }
  }
  return mesh;
}

}  // namespace bundle
