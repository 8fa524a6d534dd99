#include "libbundle/synth/scene.h"

#include <random>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/synth/texture.h"

namespace bundle {
namespace {

int FindPrimitive(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.primitives.size(); ++i) {
    if (scene.primitives[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(Scene, PresetsValidate) {
  for (ScenePreset preset : {ScenePreset::kRoom, ScenePreset::kDesk,
                             ScenePreset::kCorridor, ScenePreset::kHalfPlain}) {
    const Scene scene = MakeScene(preset, 3);
    std::string error;
    EXPECT_TRUE(scene.Validate(&error)) << ScenePresetName(preset) << error;
    EXPECT_GE(scene.primitives.size(), 15u);
    EXPECT_GE(scene.lights.size(), 1u);
  }
}

TEST(Scene, ParsePresetNamesAllowedValues) {
  EXPECT_TRUE(ParseScenePreset("corridor").ok());
  EXPECT_EQ(ParseScenePreset("half_plain").value(), ScenePreset::kHalfPlain);
  const StatusOr<ScenePreset> bad = ParseScenePreset("kitchen");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(),
            "scene = 'kitchen'; must be one of room, desk, corridor, "
            "half_plain");
}

TEST(Scene, HalfPlainLooksUniformIntoTheWestHalf) {
  // From the loop's east point, every ray towards the west half hits an
  // unlit plain primitive, and the colours differ by at most the plain
  // texture's 3 % (no shading edges between faces): nothing for a keypoint
  // detector. Towards the east, the textured walls are lit.
  const Scene scene = MakeScene(ScenePreset::kHalfPlain, 0);
  const SceneRayCaster caster(scene);
  const Vector3d eye(1.3, 0.0, 1.45);
  const Vector3d forward = (Vector3d(-2.0, 0.0, 0.8) - eye).normalized();
  const Vector3d right = forward.cross(Vector3d::UnitZ()).normalized();
  const Vector3d up = right.cross(forward);
  double lo = 1e9, hi = 0;
  int hits = 0;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -8; j <= 8; ++j) {
      const Vector3d d =
          (forward + std::tan(0.05 * i) * right + std::tan(0.05 * j) * up)
              .normalized();
      RayHit hit;
      ASSERT_TRUE(caster.Intersect(eye, d, 0.0, 10.0, &hit));
      const Material& m = scene.primitives[hit.primitive].material;
      EXPECT_EQ(m.type, TextureType::kPlain)
          << scene.primitives[hit.primitive].name;
      EXPECT_FALSE(m.lit) << scene.primitives[hit.primitive].name;
      const double grey = caster.Shade(hit).mean();
      lo = std::min(lo, grey);
      hi = std::max(hi, grey);
      ++hits;
    }
  }
  EXPECT_EQ(hits, 21 * 17);
  EXPECT_LT((hi - lo) / lo, 0.035) << lo << " " << hi;
  const int east = FindPrimitive(scene, "wall_east");
  ASSERT_GE(east, 0);
  EXPECT_TRUE(scene.primitives[east].material.lit);
  EXPECT_NE(scene.primitives[east].material.type, TextureType::kPlain);
}

TEST(Scene, ValidateNamesPrimitiveAndKey) {
  Scene scene = MakeScene(ScenePreset::kRoom, 0);
  scene.primitives[2].size = Vector3d(0.0, 1.0, 1.0);
  std::string error;
  EXPECT_FALSE(scene.Validate(&error));
  EXPECT_EQ(error.rfind("scene.primitives[2] (" + scene.primitives[2].name +
                            ").size = (0 1 1); must be > 0",
                        0),
            0u)
      << error;

  scene = MakeScene(ScenePreset::kRoom, 0);
  scene.primitives[0].material.scale_m = 0.0;
  EXPECT_FALSE(scene.Validate(&error));
  EXPECT_EQ(error,
            "scene.primitives[0] (floor).material.scale_m = 0; must be "
            "> 0");

  scene.primitives.clear();
  EXPECT_FALSE(scene.Validate(&error));
  EXPECT_NE(error.find("scene.primitives is empty"), std::string::npos);
}

TEST(SceneRayCaster, HitsWallAtExactDistanceWithInwardNormal) {
  const Scene scene = MakeScene(ScenePreset::kRoom, 0);
  const SceneRayCaster caster(scene);
  RayHit hit;
  ASSERT_TRUE(caster.Intersect(Vector3d(0.0, 0.0, 1.2), Vector3d::UnitY(), 0.01,
                               100.0, &hit));
  EXPECT_EQ(scene.primitives[hit.primitive].name, "wall_north");
  EXPECT_NEAR(hit.distance, 1.5, 1e-12);
  EXPECT_NEAR((hit.normal_in_world - Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
  // Quads are one-sided: from behind the wall nothing is hit there.
  EXPECT_FALSE(caster.Intersect(Vector3d(0.0, 2.0, 1.2), -Vector3d::UnitY(),
                                0.01, 0.4, &hit));
}

TEST(SceneRayCaster, HitsTableTopFromAbove) {
  const Scene scene = MakeScene(ScenePreset::kRoom, 0);
  const SceneRayCaster caster(scene);
  RayHit hit;
  ASSERT_TRUE(caster.Intersect(Vector3d(0.0, 0.1, 2.0), -Vector3d::UnitZ(),
                               0.01, 100.0, &hit));
  EXPECT_EQ(scene.primitives[hit.primitive].name, "table_top");
  EXPECT_NEAR(hit.distance, 2.0 - 0.75, 1e-12);
  EXPECT_NEAR(hit.normal_in_world.z(), 1.0, 1e-12);
}

TEST(SceneRayCaster, SphereAndCylinderDistances) {
  const Scene scene = MakeScene(ScenePreset::kRoom, 0);
  const SceneRayCaster caster(scene);
  const Primitive& ball = scene.primitives[FindPrimitive(scene, "beach_ball")];
  const Vector3d c = ball.world_from_object.translation();
  RayHit hit;
  ASSERT_TRUE(caster.Intersect(c + Vector3d(1.0, 0.0, 0.0), -Vector3d::UnitX(),
                               0.01, 100.0, &hit));
  EXPECT_EQ(scene.primitives[hit.primitive].name, "beach_ball");
  EXPECT_NEAR(hit.distance, 1.0 - ball.size.x(), 1e-12);

  const Primitive& bin = scene.primitives[FindPrimitive(scene, "bin")];
  const Vector3d b = bin.world_from_object.translation();
  ASSERT_TRUE(caster.Intersect(b + Vector3d(-1.0, 0.0, 0.0), Vector3d::UnitX(),
                               0.01, 100.0, &hit));
  EXPECT_EQ(scene.primitives[hit.primitive].name, "bin");
  EXPECT_NEAR(hit.distance, 1.0 - bin.size.x(), 1e-12);
  // Its top cap from above.
  ASSERT_TRUE(caster.Intersect(b + Vector3d(0.0, 0.0, 1.0), -Vector3d::UnitZ(),
                               0.01, 100.0, &hit));
  EXPECT_NEAR(hit.distance, 1.0 - 0.5 * bin.size.z(), 1e-12);
  EXPECT_NEAR(hit.normal_in_world.z(), 1.0, 1e-12);
}

// The GT mesh lies on the rendered surfaces and carries the rendered colour.
TEST(BuildSceneMesh, VerticesOnSurfacesWithRenderedColours) {
  for (ScenePreset preset : {ScenePreset::kRoom, ScenePreset::kCorridor}) {
    const Scene scene = MakeScene(preset, 1);
    const TriangleMesh mesh = BuildSceneMesh(scene, 0.05);
    ASSERT_GT(mesh.vertices.size(), 1000u);
    ASSERT_EQ(mesh.normals.size(), mesh.vertices.size());
    ASSERT_EQ(mesh.colors.size(), mesh.vertices.size());
    const SceneRayCaster caster(scene);
    std::mt19937 rng(5);
    std::uniform_int_distribution<size_t> pick(0, mesh.vertices.size() - 1);
    int checked = 0;
    int on_surface = 0;
    int same_color = 0;
    for (int k = 0; k < 2000; ++k) {
      const size_t i = pick(rng);
      const Vector3d p = mesh.vertices[i].cast<double>();
      const Vector3d n = mesh.normals[i].cast<double>();
      ASSERT_NEAR(n.norm(), 1.0, 1e-5);
      RayHit hit;
      // Step 1 cm out along the normal and look back.
      if (!caster.Intersect(p + 0.01 * n, -n, 1e-4, 1.0, &hit)) continue;
      ++checked;
      if (std::abs(hit.distance - 0.01) > 1e-5) continue;  // occluder, edge
      ++on_surface;
      const Vector3d c = caster.Shade(hit) * 255.0;
      const Vector3d mesh_color = mesh.colors[i].cast<double>();
      // Vertices on texture discontinuities (poster cells, checkers) may
      // fall on either side in float precision.
      same_color += (c - mesh_color).cwiseAbs().maxCoeff() <= 1.01;
    }
    EXPECT_GT(checked, 1500);
    // Posters and doors 3 mm in front of walls hide some wall vertices.
    EXPECT_GT(on_surface, 0.85 * checked) << ScenePresetName(preset);
    EXPECT_GT(same_color, 0.9 * on_surface) << ScenePresetName(preset);
  }
}

TEST(BuildSceneMesh, FacesAreCounterClockwiseFromOutside) {
  const Scene scene = MakeScene(ScenePreset::kDesk, 0);
  const TriangleMesh mesh = BuildSceneMesh(scene, 0.1);
  ASSERT_FALSE(mesh.faces.empty());
  for (const Vector3i& f : mesh.faces) {
    ASSERT_GE(f.minCoeff(), 0);
    ASSERT_LT(f.maxCoeff(), static_cast<int>(mesh.vertices.size()));
    const Vector3f e1 = mesh.vertices[f[1]] - mesh.vertices[f[0]];
    const Vector3f e2 = mesh.vertices[f[2]] - mesh.vertices[f[0]];
    const Vector3f n =
        mesh.normals[f[0]] + mesh.normals[f[1]] + mesh.normals[f[2]];
    EXPECT_GT(e1.cross(e2).dot(n), 0.0f);
  }
}

// Textured surfaces vary at several scales; the weak-texture ones barely.
TEST(Material, PlainIsWeakPosterIsStrong) {
  auto luminance_std = [](const Material& m, double extent) {
    double sum = 0.0;
    double sum_sq = 0.0;
    int n = 0;
    for (int i = 0; i < 100; ++i) {
      for (int j = 0; j < 100; ++j) {
        const Vector2d uv(extent * i / 100.0, extent * j / 100.0);
        const Vector3d c =
            EvaluateMaterial(m, uv, Vector3d(uv.x(), uv.y(), 0.0));
        const double l = c.mean();
        sum += l;
        sum_sq += l * l;
        ++n;
      }
    }
    const double mean = sum / n;
    return std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
  };
  Material plain;
  plain.type = TextureType::kPlain;
  Material poster;
  poster.type = TextureType::kPoster;
  poster.scale_m = 0.15;
  Material noise;
  noise.type = TextureType::kNoise;
  EXPECT_LT(luminance_std(plain, 1.0), 0.01);
  EXPECT_GT(luminance_std(poster, 1.0), 0.1);
  EXPECT_GT(luminance_std(noise, 1.0), 0.05);
  // Fine structure too: within one 5 cm patch the noise still varies.
  EXPECT_GT(luminance_std(noise, 0.05), 0.01);
}

TEST(Material, ValidateMessages) {
  Material m;
  std::string error;
  EXPECT_TRUE(m.Validate(&error));
  m.octaves = 0;
  EXPECT_FALSE(m.Validate(&error));
  EXPECT_EQ(error, "material.octaves = 0; must be in [1, 10]");
  m = Material();
  m.color_a = Vector3d(1.5, 0, 0);
  EXPECT_FALSE(m.Validate(&error));
  EXPECT_EQ(error.rfind("material.color_a = (", 0), 0u);
}

}  // namespace
}  // namespace bundle
