#include "libbundle/tsdf/marching_cubes.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/io/ply.h"
#include "tests/libbundle/tsdf/analytic_scene.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::AnalyticScene;
using testing::FuseScene;
using testing::TestCamera;
using testing::TestPoses;

// Sets every voxel of the blocks within `block_radius` of the origin from
// `sdf(world point)`, weight 1.
template <typename Fn>
void FillVolume(int block_radius, const Fn& sdf, TsdfVolume* volume) {
  for (int bz = -block_radius; bz < block_radius; ++bz) {
    for (int by = -block_radius; by < block_radius; ++by) {
      for (int bx = -block_radius; bx < block_radius; ++bx) {
        TsdfBlock* block = volume->AllocateBlock(Vector3i(bx, by, bz));
        for (int z = 0; z < kTsdfBlockSize; ++z) {
          for (int y = 0; y < kTsdfBlockSize; ++y) {
            for (int x = 0; x < kTsdfBlockSize; ++x) {
              const Vector3i voxel =
                  kTsdfBlockSize * block->index + Vector3i(x, y, z);
              TsdfVoxel& v = block->voxels[TsdfBlock::LinearIndex(x, y, z)];
              v.sdf = static_cast<float>(
                  sdf(volume->voxel_size() * voxel.cast<double>()));
              v.weight = 1.0f;
              v.color = Vector3f(10.0f, 20.0f, 30.0f);
            }
          }
        }
      }
    }
  }
}

// Every directed edge once and its reverse once: a closed, consistently
// oriented 2-manifold (the mesh of a surface that does not leave the volume).
void ExpectClosedAndOriented(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const Vector3i& f : mesh.faces) {
    ASSERT_NE(f[0], f[1]);
    ASSERT_NE(f[1], f[2]);
    ASSERT_NE(f[0], f[2]);
    for (int i = 0; i < 3; ++i) ++directed[{f[i], f[(i + 1) % 3]}];
  }
  int64_t bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0) << "of " << directed.size() << " directed edges";
}

TEST(MarchingCubesTable, CutsEveryCrossingEdge) {
  EXPECT_TRUE(internal::MarchingCubesTriangles(0).empty());
  EXPECT_TRUE(internal::MarchingCubesTriangles(255).empty());
  EXPECT_EQ(internal::MarchingCubesTriangles(1).size(), 3u);
  for (int mask = 1; mask < 255; ++mask) {
    const std::vector<int>& triangles = internal::MarchingCubesTriangles(mask);
    ASSERT_EQ(triangles.size() % 3, 0u);
    std::set<int> used(triangles.begin(), triangles.end());
    for (int edge = 0; edge < 12; ++edge) {
      const int axis = edge / 4;
      int low = 0;
      low |= (edge & 1) << ((axis + 1) % 3);
      low |= ((edge >> 1) & 1) << ((axis + 2) % 3);
      const int high = low | (1 << axis);
      const bool crossing = ((mask >> low) & 1) != ((mask >> high) & 1);
      EXPECT_EQ(used.count(edge) == 1, crossing) << mask << " " << edge;
    }
  }
}

TEST(MarchingCubes, ExactSphereIsClosedAccurateAndOutwardFacing) {
  TsdfOptions options;
  options.voxel_size = 0.01;
  TsdfVolume volume{options};
  const Vector3d center(0.013, -0.021, 0.007);  // off the grid
  const double radius = 0.2;
  FillVolume(
      4, [&](const Vector3d& p) { return (p - center).norm() - radius; },
      &volume);
  const StatusOr<TriangleMesh> mesh = ExtractMesh(volume, {});
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_GT(mesh->faces.size(), 1000u);
  ASSERT_EQ(mesh->normals.size(), mesh->vertices.size());
  ASSERT_EQ(mesh->colors.size(), mesh->vertices.size());
  ExpectClosedAndOriented(*mesh);
  // Euler characteristic of a sphere: V - E + F = 2 (E = 3F / 2).
  EXPECT_EQ(static_cast<int64_t>(mesh->vertices.size()) -
                static_cast<int64_t>(mesh->faces.size()) / 2,
            2);
  double max_error = 0.0;
  double min_normal_dot = 1.0;
  for (size_t i = 0; i < mesh->vertices.size(); ++i) {
    const Vector3d p = mesh->vertices[i].cast<double>();
    max_error = std::max(max_error, std::abs((p - center).norm() - radius));
    min_normal_dot = std::min(
        min_normal_dot,
        mesh->normals[i].cast<double>().dot((p - center).normalized()));
    EXPECT_EQ(mesh->colors[i], Vector3ub(10, 20, 30));
  }
  EXPECT_LT(max_error, 0.05 * options.voxel_size);
  EXPECT_GT(min_normal_dot, 0.99);
  for (const Vector3i& f : mesh->faces) {
    const Vector3d a = mesh->vertices[f[0]].cast<double>();
    const Vector3d b = mesh->vertices[f[1]].cast<double>();
    const Vector3d c = mesh->vertices[f[2]].cast<double>();
    const Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    EXPECT_GT(n.dot((a + b + c) / 3.0 - center), 0.0);
  }
}

TEST(MarchingCubes, RandomFieldGivesClosedSurfaces) {
  // Noise exercises every cube configuration, the ambiguous ones included;
  // the field is positive near the border so all surfaces close.
  TsdfVolume volume{TsdfOptions()};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  const double border = 0.02 * kTsdfBlockSize - 0.025;
  FillVolume(
      2,
      [&](const Vector3d& p) {
        return p.cwiseAbs().maxCoeff() > border ? 1.0 : noise(rng);
      },
      &volume);
  // Metre-sized jumps everywhere: no skirt filter, every crossing meshed.
  MarchingCubesOptions options;
  options.max_sdf_jump = 0.0;
  const StatusOr<TriangleMesh> mesh = ExtractMesh(volume, options);
  ASSERT_TRUE(mesh.ok());
  EXPECT_GT(mesh->faces.size(), 10000u);
  ExpectClosedAndOriented(*mesh);
}

TEST(MarchingCubes, SkipsLowWeightVoxelsAndValidates) {
  TsdfVolume volume{TsdfOptions()};
  FillVolume(
      2, [](const Vector3d& p) { return p.norm() - 0.05; }, &volume);
  MarchingCubesOptions options;
  options.min_weight = 2.0;  // every voxel has weight 1
  StatusOr<TriangleMesh> mesh = ExtractMesh(volume, options);
  ASSERT_TRUE(mesh.ok());
  EXPECT_TRUE(mesh->faces.empty());
  EXPECT_TRUE(mesh->vertices.empty());

  options.min_weight = 0.0;
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "mesh.min_weight = 0; must be > 0");
  mesh = ExtractMesh(volume, options);
  EXPECT_EQ(mesh.status().code(), StatusCode::kInvalidArgument);
}

// A plane z = 1.5 cm (y < 0) beside a silhouette skirt (y >= 0): the far
// side of an object's truncation band (-4 cm) next to free space (+4 cm),
// a zero crossing that jumps 8 voxels. max_sdf_jump drops the skirt and
// keeps every cube of the plane.
TEST(MarchingCubes, MaxSdfJumpDropsSilhouetteSkirts) {
  TsdfVolume volume{TsdfOptions()};
  ASSERT_EQ(volume.voxel_size(), 0.01);
  FillVolume(
      2,
      [](const Vector3d& p) {
        if (p.y() < 0.0) return p.z() - 0.015;
        return p.x() < 0.005 ? -0.04 : 0.04;
      },
      &volume);
  const auto on_plane = [](const TriangleMesh& mesh, const Vector3i& f) {
    for (int k = 0; k < 3; ++k) {
      const Vector3f& v = mesh.vertices[f[k]];
      if (v.y() > -0.015f || std::abs(v.z() - 0.015f) > 1e-4f) return false;
    }
    return true;
  };
  const auto count = [&](const TriangleMesh& mesh, int* plane, int* other) {
    *plane = 0;
    *other = 0;
    for (const Vector3i& f : mesh.faces)
      ++(on_plane(mesh, f) ? *plane : *other);
  };
  MarchingCubesOptions options;
  EXPECT_EQ(options.max_sdf_jump, 3.0);
  options.max_sdf_jump = 0.0;
  StatusOr<TriangleMesh> all = ExtractMesh(volume, options);
  ASSERT_TRUE(all.ok());
  options.max_sdf_jump = 3.0;
  StatusOr<TriangleMesh> filtered = ExtractMesh(volume, options);
  ASSERT_TRUE(filtered.ok());
  int plane_all = 0, other_all = 0, plane_filtered = 0, other_filtered = 0;
  count(*all, &plane_all, &other_all);
  count(*filtered, &plane_filtered, &other_filtered);
  EXPECT_GT(plane_all, 100);
  EXPECT_GT(other_all, 100);  // the skirt
  EXPECT_EQ(plane_filtered, plane_all);
  // Only cubes at the seam between the plane and the skirt (y within a
  // voxel of 0) may remain besides the plane.
  for (const Vector3i& f : filtered->faces) {
    if (on_plane(*filtered, f)) continue;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(filtered->vertices[f[k]].y()), 0.0201f);
    }
  }

  options.max_sdf_jump = -1.0;
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "mesh.max_sdf_jump = -1; must be >= 0");
}

TEST(MarchingCubes, FusedSceneMeshLiesOnTheSurface) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  TsdfVolume volume{TsdfOptions()};
  FuseScene(scene, TestPoses(scene), camera, &volume);
  const StatusOr<TriangleMesh> mesh = ExtractMesh(volume, {});
  ASSERT_TRUE(mesh.ok());
  ASSERT_GT(mesh->vertices.size(), 5000u);
  std::vector<double> errors;
  int64_t sphere_vertices = 0;
  int64_t red = 0;
  for (size_t i = 0; i < mesh->vertices.size(); ++i) {
    const Vector3d p = mesh->vertices[i].cast<double>();
    errors.push_back(scene.DistanceToSurface(p));
    if (std::abs((p - scene.sphere_center).norm() - scene.sphere_radius) <
        0.01) {
      ++sphere_vertices;
      // Limb voxels of some views also see the wall behind: count the
      // vertices whose colour is mostly the sphere's.
      const Vector3i rgb = mesh->colors[i].cast<int>();
      if (rgb.x() > 120 && rgb.z() < 120) ++red;
    }
  }
  std::sort(errors.begin(), errors.end());
  const double voxel = volume.voxel_size();
  const double median = errors[errors.size() / 2];
  const double p95 = errors[errors.size() * 95 / 100];
  const double p99 = errors[errors.size() * 99 / 100];
  const double max_error = errors.back();
  RecordProperty("median_mm", std::to_string(median * 1e3));
  RecordProperty("p95_mm", std::to_string(p95 * 1e3));
  RecordProperty("p99_mm", std::to_string(p99 * 1e3));
  RecordProperty("max_mm", std::to_string(max_error * 1e3));
  EXPECT_LT(median, 0.1 * voxel);
  EXPECT_LT(p95, 0.1 * voxel);
  // Outliers sit on the limbs, where projective distances are poorest.
  EXPECT_LT(p99, 0.5 * voxel);
  EXPECT_LT(max_error, 1.5 * voxel);
  EXPECT_GT(sphere_vertices, 1000);
  RecordProperty("sphere_colour_fraction",
                 std::to_string(static_cast<double>(red) / sphere_vertices));
  EXPECT_GT(red, sphere_vertices * 8 / 10);
}

TEST(MarchingCubes, MeshIsIdenticalForOneAndTwoThreads) {
  const AnalyticScene scene;
  const CameraIntrinsics camera = TestCamera();
  TsdfOptions options;
  options.num_threads = 1;
  TsdfVolume one{options};
  options.num_threads = 2;
  TsdfVolume two{options};
  FuseScene(scene, TestPoses(scene), camera, &one);
  FuseScene(scene, TestPoses(scene), camera, &two);
  MarchingCubesOptions mc;
  mc.num_threads = 1;
  const StatusOr<TriangleMesh> a = ExtractMesh(one, mc);
  mc.num_threads = 2;
  const StatusOr<TriangleMesh> b = ExtractMesh(two, mc);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->vertices.size(), b->vertices.size());
  ASSERT_EQ(a->faces.size(), b->faces.size());
  EXPECT_TRUE(a->vertices == b->vertices);
  EXPECT_TRUE(a->normals == b->normals);
  EXPECT_TRUE(a->colors == b->colors);
  EXPECT_TRUE(a->faces == b->faces);
}

TEST(MarchingCubes, MeshRoundTripsThroughBinaryPly) {
  TsdfVolume volume{TsdfOptions()};
  FillVolume(
      2, [](const Vector3d& p) { return p.norm() - 0.1; }, &volume);
  const StatusOr<TriangleMesh> mesh = ExtractMesh(volume, {});
  ASSERT_TRUE(mesh.ok());
  testing::ScopedTempDir dir;
  const std::string path = dir.File("mesh.ply");
  ASSERT_TRUE(WritePly(path, *mesh, PlyFormat::kBinaryLittleEndian).ok());
  const StatusOr<TriangleMesh> read = ReadPly(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_TRUE(read->vertices == mesh->vertices);
  EXPECT_TRUE(read->faces == mesh->faces);
  EXPECT_TRUE(read->colors == mesh->colors);
}

}  // namespace
}  // namespace bundle
