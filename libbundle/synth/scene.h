// Synthetic indoor scenes built from analytic primitives (quads, oriented
// boxes, cylinders, spheres), their ray casting and shading, and their
// ground-truth triangle mesh.
//
// World frame of every preset: z up, floor at z = 0, metres. Quads are
// one-sided surfaces (room walls face inwards); boxes, cylinders and spheres
// are solids seen from outside. Shading is Lambertian under point lights plus
// ambient, with no shadows, so a surface point has one colour for every view
// (the GT mesh carries it as vertex colour).
#ifndef LIBBUNDLE_SYNTH_SCENE_H_
#define LIBBUNDLE_SYNTH_SCENE_H_

#include <string>
#include <vector>

#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/geometry/triangle_mesh.h"
#include "libbundle/synth/texture.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

enum class PrimitiveType {
  kQuad,      // Rectangle size.x by size.y in the object xy plane, centred at
              // the origin, facing object +z (one-sided).
  kBox,       // Box of full extents size, centred at the origin.
  kCylinder,  // Capped cylinder along object z, radius size.x, height size.z,
              // centred at the origin.
  kSphere,    // Sphere of radius size.x at the origin.
};

std::string PrimitiveTypeName(PrimitiveType type);

struct Primitive {
  std::string name;
  PrimitiveType type = PrimitiveType::kBox;
  Pose3d world_from_object;
  Vector3d size = Vector3d(1.0, 1.0, 1.0);  // metres, see PrimitiveType
  Material material;
};

struct PointLight {
  Vector3d position_in_world = Vector3d(0.0, 0.0, 2.4);  // metres
  // Irradiance scale at 0 m; falls off as 1 / (1 + falloff * d^2).
  double intensity = 0.6;
  double falloff = 0.12;  // 1/m^2
};

// Where the trajectory presets move the camera in this scene.
struct SceneAnchors {
  Vector3d orbit_center = Vector3d(0.0, 0.0, 0.0);  // metres; z ignored
  Vector2d orbit_radii = Vector2d(1.2, 0.9);        // metres (x, y)
  double eye_height = 1.4;                          // metres above the floor
  // Point the loop/fast cameras look at; with look_ahead, the loop camera
  // instead looks at the orbit point `look_ahead_phase` of a turn ahead,
  // scaled by look_ahead_scale (walking down a corridor).
  Vector3d look_target = Vector3d(0.0, 0.0, 0.8);
  bool look_ahead = false;
  double look_ahead_phase = 0.12;
  double look_ahead_scale = 1.3;
  // The desk sweep: the eye moves between these two points looking along
  // sweep_view_direction.
  Vector3d sweep_start = Vector3d(-0.6, -0.6, 1.25);
  Vector3d sweep_end = Vector3d(0.6, -0.6, 1.25);
  Vector3d sweep_view_direction = Vector3d(0.0, 1.0, -1.0);
};

// room:       a 4 x 3 m room, textured walls, a table with clutter, a plain
//             wall and cabinet;
// desk:       the same room, denser clutter, cameras closer to the table;
// corridor:   an 8 m corridor (a degenerate case for ICP: sliding along it);
// half_plain: the room's west half (x < 0; the floor to x < 0.5) is one
//             unlit plain colour -- walls, floor, ceiling, boxes, steps, a
//             pillar and a ball -- and its east half is textured. The loop
//             camera looks into the plain half for about the middle half of
//             its first half turn: keypoints fail there, while the corner's
//             walls, the floor and the solids pin all six degrees of freedom
//             for ICP.
enum class ScenePreset { kRoom, kDesk, kCorridor, kHalfPlain };

inline constexpr EnumName<ScenePreset> kScenePresetNames[] = {
    {ScenePreset::kRoom, "room"},
    {ScenePreset::kDesk, "desk"},
    {ScenePreset::kCorridor, "corridor"},
    {ScenePreset::kHalfPlain, "half_plain"}};

std::string ScenePresetName(ScenePreset preset);
// "room" | "desk" | "corridor" | "half_plain"; InvalidArgument naming the
// allowed values.
StatusOr<ScenePreset> ParseScenePreset(const std::string& name);

struct Scene {
  std::string name;
  std::vector<Primitive> primitives;
  std::vector<PointLight> lights;
  double ambient = 0.35;  // ambient irradiance, albedo fraction
  SceneAnchors anchors;

  // Checks sizes > 0, finite poses, materials, at least one primitive.
  // Messages name the primitive, e.g.
  // "scene.primitives[3] (table_top).size = (0 1 1); must be > 0".
  bool Validate(std::string* error) const;
};

// The presets. `seed` varies texture seeds (layout stays fixed so trajectory
// anchors stay valid).
Scene MakeScene(ScenePreset preset, uint32_t seed);

// A ray hit.
struct RayHit {
  double distance = 0.0;  // along the unit ray direction, metres
  int primitive = -1;     // index into Scene::primitives
  Vector3d point_in_world = Vector3d::Zero();
  Vector3d normal_in_world = Vector3d::UnitZ();  // the surface's own normal
  Vector3d point_in_object = Vector3d::Zero();
  Vector2d uv = Vector2d::Zero();  // surface parametrisation, metres
};

// Ray caster over a scene; precomputes per-primitive frames and bounding
// spheres. Immutable after construction and safe to share between threads.
// The scene must outlive it.
class SceneRayCaster {
 public:
  explicit SceneRayCaster(const Scene& scene);

  // Nearest hit with distance in (min_distance, max_distance] along
  // `direction` (unit length). False if nothing is hit.
  bool Intersect(const Vector3d& origin, const Vector3d& direction,
                 double min_distance, double max_distance, RayHit* hit) const;
  // The same over a subset of primitives (indices into Scene::primitives),
  // e.g. those whose bounds meet an image tile's frustum.
  bool Intersect(const Vector3d& origin, const Vector3d& direction,
                 double min_distance, double max_distance,
                 const std::vector<int>& candidates, RayHit* hit) const;

  // Bounding sphere of primitive i in world coordinates (centre, radius).
  Vector3d BoundCenter(int i) const { return prepared_[i].bound_center; }
  double BoundRadius(int i) const { return prepared_[i].bound_radius; }

  // Shaded colour (linear RGB, [0, 1]) of a surface point: albedo times
  // (ambient + sum of Lambertian point-light terms). View independent.
  Vector3d Shade(int primitive, const Vector3d& point_in_world,
                 const Vector3d& normal_in_world, const Vector2d& uv,
                 const Vector3d& point_in_object) const;
  Vector3d Shade(const RayHit& hit) const {
    return Shade(hit.primitive, hit.point_in_world, hit.normal_in_world, hit.uv,
                 hit.point_in_object);
  }

  const Scene& scene() const { return scene_; }

 private:
  struct Prepared {
    Matrix3d world_from_object_rotation;
    Matrix3d object_from_world_rotation;
    Vector3d translation;
    Vector3d bound_center;
    double bound_radius;
    double bound_radius_sq;
  };
  // Tests primitive i; on a nearer hit updates *best and the outputs.
  void TestPrimitive(int i, const Vector3d& origin, const Vector3d& direction,
                     double min_distance, double* best, int* best_index,
                     Vector3d* best_normal_obj) const;
  bool FinishHit(const Vector3d& origin, const Vector3d& direction, double best,
                 int best_index, const Vector3d& best_normal_obj,
                 RayHit* hit) const;
  const Scene& scene_;
  std::vector<Prepared> prepared_;
};

// Triangulates every primitive with edges no longer than max_edge_m (metres),
// with per-vertex normals and shaded colours (RGB) from the same functions the
// renderer uses. Faces are counter-clockwise seen from the visible side.
TriangleMesh BuildSceneMesh(const Scene& scene, double max_edge_m);

}  // namespace bundle

#endif  // LIBBUNDLE_SYNTH_SCENE_H_
