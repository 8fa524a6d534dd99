#include "libbundle/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace bundle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Surface parametrisation (metres) of a point on a primitive, shared by the
// ray caster and the mesh builder so both give the same colour.
Vector2d SurfaceUv(const Primitive& prim, const Vector3d& p,
                   const Vector3d& n) {
  const Vector3d& s = prim.size;
  switch (prim.type) {
    case PrimitiveType::kQuad:
      return Vector2d(p.x() + 0.5 * s.x(), p.y() + 0.5 * s.y());
    case PrimitiveType::kBox: {
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      const int a = (axis + 1) % 3;
      const int b = (axis + 2) % 3;
      return Vector2d(p[a] + 0.5 * s[a], p[b] + 0.5 * s[b]);
    }
    case PrimitiveType::kCylinder:
      if (std::abs(n.z()) > 0.5) return Vector2d(p.x(), p.y());
      return Vector2d((std::atan2(p.y(), p.x()) + M_PI) * s.x(), p.z());
    case PrimitiveType::kSphere:
      return Vector2d((std::atan2(p.y(), p.x()) + M_PI) * s.x(), p.z());
  }
  return Vector2d::Zero();
}

double PrimitiveBoundRadius(const Primitive& prim) {
  const Vector3d& s = prim.size;
  switch (prim.type) {
    case PrimitiveType::kQuad:
      return 0.5 * std::hypot(s.x(), s.y());
    case PrimitiveType::kBox:
      return 0.5 * s.norm();
    case PrimitiveType::kCylinder:
      return std::hypot(s.x(), 0.5 * s.z());
    case PrimitiveType::kSphere:
      return s.x();
  }
  return 0.0;
}

// Nearest hit in object coordinates with t in (t_min, t_max); writes t and
// the object-frame normal.
bool IntersectObject(const Primitive& prim, const Vector3d& o,
                     const Vector3d& d, double t_min, double t_max, double* t,
                     Vector3d* n) {
  const Vector3d& s = prim.size;
  switch (prim.type) {
    case PrimitiveType::kQuad: {
      // One-sided: only rays travelling against the +z normal hit.
      if (!(d.z() < -1e-12) || !(o.z() > 0.0)) return false;
      const double tt = -o.z() / d.z();
      if (tt <= t_min || tt >= t_max) return false;
      const double x = o.x() + tt * d.x();
      const double y = o.y() + tt * d.y();
      if (std::abs(x) > 0.5 * s.x() || std::abs(y) > 0.5 * s.y()) return false;
      *t = tt;
      *n = Vector3d::UnitZ();
      return true;
    }
    case PrimitiveType::kBox: {
      double t_enter = -kInf;
      double t_exit = kInf;
      int axis = -1;
      for (int a = 0; a < 3; ++a) {
        const double h = 0.5 * s[a];
        if (std::abs(d[a]) < 1e-15) {
          if (std::abs(o[a]) > h) return false;
          continue;
        }
        double t1 = (-h - o[a]) / d[a];
        double t2 = (h - o[a]) / d[a];
        if (t1 > t2) std::swap(t1, t2);
        if (t1 > t_enter) {
          t_enter = t1;
          axis = a;
        }
        t_exit = std::min(t_exit, t2);
        if (t_enter > t_exit) return false;
      }
      // Seen from outside only.
      if (axis < 0 || t_enter <= t_min || t_enter >= t_max) return false;
      *t = t_enter;
      *n = Vector3d::Zero();
      (*n)[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
      return true;
    }
    case PrimitiveType::kCylinder: {
      const double r = s.x();
      const double h = 0.5 * s.z();
      double best = t_max;
      bool found = false;
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-15) {
        const double b = o.x() * d.x() + o.y() * d.y();
        const double c = o.x() * o.x() + o.y() * o.y() - r * r;
        const double disc = b * b - a * c;
        if (disc >= 0.0) {
          const double tt = (-b - std::sqrt(disc)) / a;
          const double z = o.z() + tt * d.z();
          if (tt > t_min && tt < best && std::abs(z) <= h) {
            best = tt;
            *n = Vector3d(o.x() + tt * d.x(), o.y() + tt * d.y(), 0.0) / r;
            found = true;
          }
        }
      }
      if (std::abs(d.z()) > 1e-15) {
        const double cap_z = o.z() > h ? h : (o.z() < -h ? -h : 0.0);
        if (cap_z != 0.0) {
          const double tt = (cap_z - o.z()) / d.z();
          const double x = o.x() + tt * d.x();
          const double y = o.y() + tt * d.y();
          if (tt > t_min && tt < best && x * x + y * y <= r * r) {
            best = tt;
            *n = Vector3d(0.0, 0.0, cap_z > 0.0 ? 1.0 : -1.0);
            found = true;
          }
        }
      }
      if (found) *t = best;
      return found;
    }
    case PrimitiveType::kSphere: {
      const double r = s.x();
      const double b = o.dot(d);
      const double c = o.squaredNorm() - r * r;
      const double disc = b * b - c;
      if (disc < 0.0) return false;
      const double tt = -b - std::sqrt(disc);
      if (tt <= t_min || tt >= t_max) return false;
      *t = tt;
      *n = (o + tt * d) / r;
      return true;
    }
  }
  return false;
}

// Rotation whose z axis is `normal` and whose x axis is as close as possible
// to up_hint x normal (quads: object x runs horizontally for walls).
Matrix3d FacingRotation(const Vector3d& normal, const Vector3d& up_hint) {
  const Vector3d z = normal.normalized();
  Vector3d x = up_hint.cross(z);
  if (x.norm() < 1e-9) x = Vector3d::UnitY().cross(z);
  x.normalize();
  const Vector3d y = z.cross(x);
  Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return R;
}

Material MakeMaterial(TextureType type, const Vector3d& a, const Vector3d& b,
                      double scale, int octaves) {
  Material m;
  m.type = type;
  m.color_a = a;
  m.color_b = b;
  m.scale_m = scale;
  m.octaves = octaves;
  return m;
}

class SceneBuilder {
 public:
  explicit SceneBuilder(Scene* scene) : scene_(scene) {}

  void Quad(const std::string& name, const Vector3d& center,
            const Vector3d& normal, double sx, double sy, const Material& m,
            const Vector3d& up_hint = Vector3d::UnitZ()) {
    Add(name, PrimitiveType::kQuad,
        Pose3d(FacingRotation(normal, up_hint), center), Vector3d(sx, sy, 0.0),
        m);
  }
  // Box standing on z = center.z - size.z/2, rotated by yaw (radians).
  void Box(const std::string& name, const Vector3d& center,
           const Vector3d& size, double yaw, const Material& m) {
    Add(name, PrimitiveType::kBox,
        Pose3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ())),
               center),
        size, m);
  }
  void Cylinder(const std::string& name, const Vector3d& center, double radius,
                double height, const Material& m) {
    Add(name, PrimitiveType::kCylinder, Pose3d(Matrix3d::Identity(), center),
        Vector3d(radius, radius, height), m);
  }
  void Sphere(const std::string& name, const Vector3d& center, double radius,
              const Material& m) {
    Add(name, PrimitiveType::kSphere, Pose3d(Matrix3d::Identity(), center),
        Vector3d(radius, radius, radius), m);
  }
  void Light(const Vector3d& position, double intensity) {
    PointLight light;
    light.position_in_world = position;
    light.intensity = intensity;
    scene_->lights.push_back(light);
  }

  // An inward-facing box room [x0,x1] x [y0,y1] x [0,h]: floor, ceiling and
  // four walls.
  void Room(double x0, double x1, double y0, double y1, double h,
            const Material& floor, const Material& ceiling,
            const Material& north, const Material& south, const Material& east,
            const Material& west) {
    const double cx = 0.5 * (x0 + x1);
    const double cy = 0.5 * (y0 + y1);
    const double sx = x1 - x0;
    const double sy = y1 - y0;
    Quad("floor", Vector3d(cx, cy, 0.0), Vector3d::UnitZ(), sx, sy, floor,
         Vector3d::UnitY());
    Quad("ceiling", Vector3d(cx, cy, h), -Vector3d::UnitZ(), sx, sy, ceiling,
         Vector3d::UnitY());
    Quad("wall_north", Vector3d(cx, y1, 0.5 * h), -Vector3d::UnitY(), sx, h,
         north);
    Quad("wall_south", Vector3d(cx, y0, 0.5 * h), Vector3d::UnitY(), sx, h,
         south);
    Quad("wall_east", Vector3d(x1, cy, 0.5 * h), -Vector3d::UnitX(), sy, h,
         east);
    Quad("wall_west", Vector3d(x0, cy, 0.5 * h), Vector3d::UnitX(), sy, h,
         west);
  }

  // A table: top of size sx x sy x 0.04 at height `height` plus four legs.
  void Table(const Vector3d& center_floor, double sx, double sy, double height,
             const Material& top, const Material& legs) {
    Box("table_top", center_floor + Vector3d(0, 0, height - 0.02),
        Vector3d(sx, sy, 0.04), 0.0, top);
    for (int i = 0; i < 4; ++i) {
      const double lx = (i & 1 ? 1 : -1) * (0.5 * sx - 0.06);
      const double ly = (i & 2 ? 1 : -1) * (0.5 * sy - 0.06);
      Cylinder("table_leg_" + std::to_string(i),
               center_floor + Vector3d(lx, ly, 0.5 * (height - 0.04)), 0.025,
               height - 0.04, legs);
    }
  }

 private:
  void Add(const std::string& name, PrimitiveType type, const Pose3d& pose,
           const Vector3d& size, Material m) {
    Primitive prim;
    prim.name = name;
    prim.type = type;
    prim.world_from_object = pose;
    prim.size = size;
    m.seed = static_cast<uint32_t>(
        internal::HashCombine(seed_, scene_->primitives.size()));
    prim.material = m;
    scene_->primitives.push_back(prim);
  }

 public:
  uint64_t seed_ = 0;

 private:
  Scene* scene_;
};

// Palette used by the presets (linear RGB).
const Vector3d kWoodLight(0.72, 0.52, 0.32);
const Vector3d kWoodDark(0.42, 0.26, 0.14);
const Vector3d kPlainWall(0.82, 0.80, 0.74);
const Vector3d kCabinetPaint(0.30, 0.45, 0.62);
const Vector3d kGrey(0.55, 0.55, 0.56);
const Vector3d kDarkGrey(0.18, 0.18, 0.2);
const Vector3d kWhite(0.92, 0.92, 0.9);

// Desk-top clutter shared by the room and the desk presets, relative to the
// table centre on the floor; table height 0.75 m.
void AddTableClutter(SceneBuilder* b, const Vector3d& t, bool dense) {
  const double top = 0.75;
  b->Box("book_a", t + Vector3d(0.3, 0.15, top + 0.05),
         Vector3d(0.25, 0.18, 0.1), 0.3,
         MakeMaterial(TextureType::kPoster, kGrey, kDarkGrey, 0.06, 3));
  b->Box("crate", t + Vector3d(-0.35, -0.05, top + 0.08),
         Vector3d(0.2, 0.2, 0.16), -0.4,
         MakeMaterial(TextureType::kChecker, kWhite, kDarkGrey, 0.04, 2));
  b->Cylinder("can", t + Vector3d(0.0, -0.2, top + 0.1), 0.06, 0.2,
              MakeMaterial(TextureType::kStripes, Vector3d(0.8, 0.2, 0.15),
                           kWhite, 0.05, 3));
  b->Sphere("globe", t + Vector3d(-0.1, 0.22, top + 0.08), 0.08,
            MakeMaterial(TextureType::kBlobs, Vector3d(0.2, 0.35, 0.7), kWhite,
                         0.05, 3));
  if (!dense) return;
  b->Box("book_b", t + Vector3d(0.42, -0.22, top + 0.03),
         Vector3d(0.22, 0.16, 0.06), -0.2,
         MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.05, 3));
  b->Box("laptop", t + Vector3d(-0.1, -0.02, top + 0.01),
         Vector3d(0.32, 0.22, 0.02), 0.1,
         MakeMaterial(TextureType::kNoise, kDarkGrey, kGrey, 0.05, 3));
  b->Cylinder("mug", t + Vector3d(0.2, 0.3, top + 0.05), 0.04, 0.1,
              MakeMaterial(TextureType::kBlobs, Vector3d(0.9, 0.85, 0.3),
                           kDarkGrey, 0.03, 3));
  b->Sphere("ball", t + Vector3d(-0.45, 0.28, top + 0.05), 0.05,
            MakeMaterial(TextureType::kChecker, Vector3d(0.8, 0.1, 0.1), kWhite,
                         0.03, 2));
  b->Box("box_tall", t + Vector3d(0.5, 0.3, top + 0.12),
         Vector3d(0.1, 0.1, 0.24), 0.6,
         MakeMaterial(TextureType::kNoise, Vector3d(0.2, 0.6, 0.3),
                      Vector3d(0.9, 0.9, 0.5), 0.04, 3));
}

Scene MakeRoom(uint32_t seed, bool desk) {
  Scene scene;
  scene.name = desk ? "desk" : "room";
  SceneBuilder b(&scene);
  b.seed_ = seed;
  b.Room(-2.0, 2.0, -1.5, 1.5, 2.5,
         MakeMaterial(TextureType::kStripes, kWoodLight, kWoodDark, 0.12, 4),
         MakeMaterial(TextureType::kNoise, kWhite, Vector3d(0.7, 0.7, 0.68),
                      0.6, 3),
         MakeMaterial(TextureType::kNoise, Vector3d(0.75, 0.62, 0.45),
                      Vector3d(0.35, 0.3, 0.25), 0.25, 5),
         MakeMaterial(TextureType::kBlobs, Vector3d(0.7, 0.72, 0.6), kDarkGrey,
                      0.2, 4),
         // The deliberately weak-texture wall.
         MakeMaterial(TextureType::kPlain, kPlainWall, kPlainWall, 1.0, 1),
         MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.3, 4));
  b.Quad("poster_north", Vector3d(-0.6, 1.497, 1.5), -Vector3d::UnitY(), 1.0,
         0.7, MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.12, 4));
  b.Quad("poster_south", Vector3d(0.7, -1.497, 1.4), Vector3d::UnitY(), 0.8,
         1.0, MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.15, 4));
  b.Quad("rug", Vector3d(0.0, 0.1, 0.002), Vector3d::UnitZ(), 2.0, 1.4,
         MakeMaterial(TextureType::kBlobs, Vector3d(0.6, 0.2, 0.2),
                      Vector3d(0.9, 0.8, 0.6), 0.15, 4),
         Vector3d::UnitY());
  const Vector3d table(0.0, 0.1, 0.0);
  b.Table(table, 1.2, 0.8, 0.75,
          MakeMaterial(TextureType::kStripes, kWoodLight, kWoodDark, 0.06, 4),
          MakeMaterial(TextureType::kPlain, kDarkGrey, kDarkGrey, 1.0, 1));
  AddTableClutter(&b, table, desk);
  // The deliberately weak-texture painted cabinet.
  b.Box(
      "cabinet", Vector3d(1.62, -1.1, 0.5), Vector3d(0.6, 0.45, 1.0), 0.0,
      MakeMaterial(TextureType::kPlain, kCabinetPaint, kCabinetPaint, 1.0, 1));
  b.Box("chest", Vector3d(-1.5, 1.05, 0.25), Vector3d(0.5, 0.5, 0.5), 0.2,
        MakeMaterial(TextureType::kNoise, Vector3d(0.3, 0.5, 0.3),
                     Vector3d(0.8, 0.75, 0.5), 0.1, 5));
  b.Cylinder("bin", Vector3d(1.55, 1.1, 0.3), 0.18, 0.6,
             MakeMaterial(TextureType::kStripes, kGrey, kDarkGrey, 0.08, 3));
  b.Sphere("beach_ball", Vector3d(-1.3, -1.0, 0.2), 0.2,
           MakeMaterial(TextureType::kBlobs, Vector3d(0.9, 0.6, 0.1),
                        Vector3d(0.1, 0.3, 0.8), 0.1, 3));
  b.Light(Vector3d(0.5, 0.3, 2.3), 0.55);
  b.Light(Vector3d(-1.2, -0.6, 2.2), 0.35);
  scene.ambient = 0.4;

  SceneAnchors& a = scene.anchors;
  a.look_target = table + Vector3d(0.0, 0.0, 0.8);
  a.orbit_center = table;
  if (desk) {
    a.orbit_radii = Vector2d(0.9, 0.7);
    a.eye_height = 1.25;
  } else {
    a.orbit_radii = Vector2d(1.3, 0.95);
    a.eye_height = 1.45;
  }
  a.sweep_start = table + Vector3d(-0.55, -0.75, 1.3);
  a.sweep_end = table + Vector3d(0.55, -0.75, 1.3);
  a.sweep_view_direction = Vector3d(0.0, 1.0, -1.1);
  return scene;
}

Scene MakeCorridor(uint32_t seed) {
  Scene scene;
  scene.name = "corridor";
  SceneBuilder b(&scene);
  b.seed_ = seed;
  const double x0 = -4.0;
  const double x1 = 4.0;
  const double y0 = -0.8;
  const double y1 = 0.8;
  const double h = 2.5;
  b.Room(x0, x1, y0, y1, h,
         MakeMaterial(TextureType::kChecker, Vector3d(0.6, 0.58, 0.52),
                      Vector3d(0.3, 0.28, 0.26), 0.3, 2),
         MakeMaterial(TextureType::kNoise, kWhite, Vector3d(0.7, 0.7, 0.68),
                      0.6, 3),
         MakeMaterial(TextureType::kNoise, Vector3d(0.7, 0.62, 0.5),
                      Vector3d(0.4, 0.35, 0.3), 0.3, 5),
         MakeMaterial(TextureType::kPlain, kPlainWall, kPlainWall, 1.0, 1),
         MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.25, 4),
         MakeMaterial(TextureType::kBlobs, Vector3d(0.6, 0.7, 0.75), kDarkGrey,
                      0.2, 4));
  // Doors (weak texture) and posters along both walls.
  for (int i = 0; i < 3; ++i) {
    const double x = -2.5 + 2.5 * i;
    b.Quad("door_south_" + std::to_string(i), Vector3d(x, y0 + 0.003, 1.0),
           Vector3d::UnitY(), 0.9, 2.0,
           MakeMaterial(TextureType::kPlain, Vector3d(0.55, 0.35, 0.2),
                        Vector3d(0.55, 0.35, 0.2), 1.0, 1));
    b.Quad("poster_south_" + std::to_string(i),
           Vector3d(x + 1.2, y0 + 0.003, 1.5), Vector3d::UnitY(), 0.7, 0.9,
           MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.12, 4));
    b.Quad("poster_north_" + std::to_string(i),
           Vector3d(x + 0.6, y1 - 0.003, 1.4), -Vector3d::UnitY(), 1.2, 0.8,
           MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.15, 4));
  }
  b.Box("crate_a", Vector3d(-3.2, 0.45, 0.3), Vector3d(0.6, 0.5, 0.6), 0.1,
        MakeMaterial(TextureType::kStripes, kWoodLight, kWoodDark, 0.07, 4));
  b.Box("crate_b", Vector3d(-3.15, 0.5, 0.75), Vector3d(0.4, 0.35, 0.3), -0.3,
        MakeMaterial(TextureType::kChecker, kWhite, kDarkGrey, 0.05, 2));
  b.Box(
      "cabinet", Vector3d(1.2, -0.55, 0.6), Vector3d(0.8, 0.45, 1.2), 0.0,
      MakeMaterial(TextureType::kPlain, kCabinetPaint, kCabinetPaint, 1.0, 1));
  b.Cylinder("bin", Vector3d(3.3, 0.5, 0.35), 0.2, 0.7,
             MakeMaterial(TextureType::kNoise, Vector3d(0.2, 0.5, 0.3),
                          Vector3d(0.8, 0.8, 0.4), 0.06, 4));
  b.Sphere("ball", Vector3d(-0.5, 0.55, 0.2), 0.2,
           MakeMaterial(TextureType::kBlobs, Vector3d(0.9, 0.6, 0.1),
                        Vector3d(0.1, 0.3, 0.8), 0.1, 3));
  b.Box("bench", Vector3d(0.2, 0.6, 0.22), Vector3d(1.4, 0.35, 0.44), 0.0,
        MakeMaterial(TextureType::kNoise, kWoodDark, kWoodLight, 0.08, 4));
  for (int i = 0; i < 3; ++i) {
    b.Light(Vector3d(-3.0 + 3.0 * i, 0.0, 2.35), 0.4);
  }
  scene.ambient = 0.4;

  SceneAnchors& a = scene.anchors;
  a.orbit_center = Vector3d(0.0, 0.0, 0.0);
  a.orbit_radii = Vector2d(2.6, 0.3);
  a.eye_height = 1.5;
  a.look_target = Vector3d(2.5, 0.0, 1.2);
  a.look_ahead = true;
  a.look_ahead_phase = 0.1;
  a.look_ahead_scale = 1.35;
  a.sweep_start = Vector3d(-1.5, -0.2, 1.4);
  a.sweep_end = Vector3d(1.5, -0.2, 1.4);
  a.sweep_view_direction = Vector3d(0.0, 1.0, -0.35);
  return scene;
}

Scene MakeHalfPlainRoom(uint32_t seed) {
  Scene scene;
  scene.name = "half_plain";
  SceneBuilder b(&scene);
  b.seed_ = seed;
  Material plain =
      MakeMaterial(TextureType::kPlain, kPlainWall, kPlainWall, 1.0, 1);
  plain.lit = false;
  const double x0 = -2.0, x1 = 2.0, y0 = -1.5, y1 = 1.5, h = 2.5;
  const double floor_split = 0.5;  // the plain floor reaches under the camera
  // Floor and ceiling in a plain west and a textured east part.
  b.Quad("floor_west", Vector3d(0.5 * (x0 + floor_split), 0.0, 0.0),
         Vector3d::UnitZ(), floor_split - x0, y1 - y0, plain,
         Vector3d::UnitY());
  b.Quad("floor_east", Vector3d(0.5 * (floor_split + x1), 0.0, 0.0),
         Vector3d::UnitZ(), x1 - floor_split, y1 - y0,
         MakeMaterial(TextureType::kStripes, kWoodLight, kWoodDark, 0.12, 4),
         Vector3d::UnitY());
  b.Quad("ceiling_west", Vector3d(0.5 * x0, 0.0, h), -Vector3d::UnitZ(), -x0,
         y1 - y0, plain, Vector3d::UnitY());
  b.Quad("ceiling_east", Vector3d(0.5 * x1, 0.0, h), -Vector3d::UnitZ(), x1,
         y1 - y0,
         MakeMaterial(TextureType::kNoise, kWhite, Vector3d(0.7, 0.7, 0.68),
                      0.6, 3),
         Vector3d::UnitY());
  // Walls: the west one and the west halves of north and south plain.
  b.Quad("wall_west", Vector3d(x0, 0.0, 0.5 * h), Vector3d::UnitX(), y1 - y0, h,
         plain);
  b.Quad("wall_north_west", Vector3d(0.5 * x0, y1, 0.5 * h), -Vector3d::UnitY(),
         -x0, h, plain);
  b.Quad("wall_south_west", Vector3d(0.5 * x0, y0, 0.5 * h), Vector3d::UnitY(),
         -x0, h, plain);
  b.Quad("wall_north_east", Vector3d(0.5 * x1, y1, 0.5 * h), -Vector3d::UnitY(),
         x1, h,
         MakeMaterial(TextureType::kNoise, Vector3d(0.75, 0.62, 0.45),
                      Vector3d(0.35, 0.3, 0.25), 0.25, 5));
  b.Quad("wall_south_east", Vector3d(0.5 * x1, y0, 0.5 * h), Vector3d::UnitY(),
         x1, h,
         MakeMaterial(TextureType::kBlobs, Vector3d(0.7, 0.72, 0.6), kDarkGrey,
                      0.2, 4));
  b.Quad("wall_east", Vector3d(x1, 0.0, 0.5 * h), -Vector3d::UnitX(), y1 - y0,
         h, MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.3, 4));
  b.Quad("poster_north", Vector3d(1.0, y1 - 0.003, 1.5), -Vector3d::UnitY(),
         1.0, 0.7,
         MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.12, 4));
  b.Quad("poster_south", Vector3d(1.0, y0 + 0.003, 1.4), Vector3d::UnitY(), 0.8,
         1.0, MakeMaterial(TextureType::kPoster, kWhite, kDarkGrey, 0.15, 4));
  // Plain solids in the west half: boxes at several yaws, steps in the
  // north-west corner, a pillar and a ball.
  b.Box("block_a", Vector3d(-1.2, -0.2, 0.35), Vector3d(0.6, 0.5, 0.7), 0.4,
        plain);
  b.Box("block_b", Vector3d(-0.6, 0.7, 0.2), Vector3d(0.4, 0.4, 0.4), -0.3,
        plain);
  b.Box("block_c", Vector3d(-1.5, -1.0, 0.5), Vector3d(0.5, 0.6, 1.0), 0.0,
        plain);
  for (int i = 0; i < 3; ++i) {
    const double height = 0.25 * (i + 1);
    b.Box("step_" + std::to_string(i),
          Vector3d(-1.8, 1.2 - 0.3 * i, 0.5 * height),
          Vector3d(0.4, 0.3, height), 0.0, plain);
  }
  b.Cylinder("pillar", Vector3d(-0.9, 0.9, 0.6), 0.15, 1.2, plain);
  b.Sphere("ball", Vector3d(-0.7, -0.5, 0.25), 0.25, plain);
  b.Box("shelf", Vector3d(-1.9, 0.0, 1.6), Vector3d(0.2, 1.0, 0.05), 0.0,
        plain);
  // Textured solids in the east half.
  b.Box("chest", Vector3d(1.4, 1.0, 0.25), Vector3d(0.5, 0.5, 0.5), 0.2,
        MakeMaterial(TextureType::kNoise, Vector3d(0.3, 0.5, 0.3),
                     Vector3d(0.8, 0.75, 0.5), 0.1, 5));
  b.Box("crate", Vector3d(1.3, -0.9, 0.2), Vector3d(0.4, 0.4, 0.4), -0.4,
        MakeMaterial(TextureType::kChecker, kWhite, kDarkGrey, 0.04, 2));
  b.Cylinder("bin", Vector3d(0.8, 1.1, 0.3), 0.18, 0.6,
             MakeMaterial(TextureType::kStripes, kGrey, kDarkGrey, 0.08, 3));
  b.Sphere("beach_ball", Vector3d(1.6, 0.0, 0.2), 0.2,
           MakeMaterial(TextureType::kBlobs, Vector3d(0.9, 0.6, 0.1),
                        Vector3d(0.1, 0.3, 0.8), 0.1, 3));
  b.Light(Vector3d(0.5, 0.3, 2.3), 0.55);
  b.Light(Vector3d(-1.2, -0.6, 2.2), 0.35);
  scene.ambient = 0.4;

  SceneAnchors& a = scene.anchors;
  a.orbit_center = Vector3d(0.0, 0.0, 0.0);
  a.orbit_radii = Vector2d(1.3, 0.95);
  a.eye_height = 1.45;
  a.look_target = Vector3d(0.0, 0.0, 0.8);
  a.sweep_start = Vector3d(-0.6, -0.75, 1.3);
  a.sweep_end = Vector3d(0.6, -0.75, 1.3);
  a.sweep_view_direction = Vector3d(0.0, 1.0, -1.1);
  return scene;
}

// Adds a grid-tessellated parametric patch: point(s, t) and normal(s, t) in
// object coordinates for s, t in [0, 1], with ns x nt cells.
template <typename PointFn, typename NormalFn>
void AddPatch(const SceneRayCaster& caster, int index, int ns, int nt,
              const PointFn& point, const NormalFn& normal,
              TriangleMesh* mesh) {
  const Primitive& prim = caster.scene().primitives[index];
  const Matrix3d R = prim.world_from_object.RotationMatrix();
  const int base = static_cast<int>(mesh->vertices.size());
  for (int j = 0; j <= nt; ++j) {
    for (int i = 0; i <= ns; ++i) {
      const double s = static_cast<double>(i) / ns;
      const double t = static_cast<double>(j) / nt;
      const Vector3d p = point(s, t);
      const Vector3d n = normal(s, t);
      const Vector3d p_world = prim.world_from_object * p;
      const Vector3d n_world = R * n;
      const Vector3d c =
          caster.Shade(index, p_world, n_world, SurfaceUv(prim, p, n), p);
      mesh->vertices.push_back(p_world.cast<float>());
      mesh->normals.push_back(n_world.cast<float>());
      mesh->colors.push_back((c * 255.0)
                                 .array()
                                 .round()
                                 .cwiseMax(0.0)
                                 .cwiseMin(255.0)
                                 .cast<uint8_t>()
                                 .matrix());
    }
  }
  auto id = [&](int i, int j) { return base + j * (ns + 1) + i; };
  auto add = [&](int a, int b, int c) {
    const Vector3f& pa = mesh->vertices[a];
    const Vector3f& pb = mesh->vertices[b];
    const Vector3f& pc = mesh->vertices[c];
    const Vector3f face_normal = (pb - pa).cross(pc - pa);
    if (face_normal.squaredNorm() < 1e-14f) return;  // pole slivers
    const Vector3f n = mesh->normals[a] + mesh->normals[b] + mesh->normals[c];
    if (face_normal.dot(n) >= 0.0f) {
      mesh->faces.emplace_back(a, b, c);
    } else {
      mesh->faces.emplace_back(a, c, b);
    }
  };
  for (int j = 0; j < nt; ++j) {
    for (int i = 0; i < ns; ++i) {
      add(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      add(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  }
}

int Cells(double length, double max_edge) {
  return std::max(1, static_cast<int>(std::ceil(length / max_edge - 1e-9)));
}

}  // namespace

std::string PrimitiveTypeName(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kQuad:
      return "quad";
    case PrimitiveType::kBox:
      return "box";
    case PrimitiveType::kCylinder:
      return "cylinder";
    case PrimitiveType::kSphere:
      return "sphere";
  }
  return "unknown";
}

std::string ScenePresetName(ScenePreset preset) {
  return EnumToName(kScenePresetNames, preset);
}

StatusOr<ScenePreset> ParseScenePreset(const std::string& name) {
  ScenePreset preset{};
  if (EnumFromName(kScenePresetNames, name, &preset)) return preset;
  return InvalidArgument("scene = '" + name + "'; must be one of " +
                         EnumNameList(kScenePresetNames));
}

bool Scene::Validate(std::string* error) const {
  std::ostringstream msg;
  if (primitives.empty()) {
    msg << "scene.primitives is empty; must hold at least one primitive";
  } else if (!(ambient >= 0.0 && ambient <= 1.0)) {
    msg << "scene.ambient = " << ambient << "; must be in [0, 1]";
  } else {
    for (size_t i = 0; i < primitives.size(); ++i) {
      const Primitive& p = primitives[i];
      const std::string key =
          "scene.primitives[" + std::to_string(i) + "] (" + p.name + ")";
      const bool is_quad = p.type == PrimitiveType::kQuad;
      if (!(p.size.x() > 0.0 && p.size.y() > 0.0 &&
            (is_quad || p.size.z() > 0.0) && p.size.allFinite())) {
        msg << key << ".size = (" << p.size.transpose() << "); must be > 0";
        break;
      }
      if (!p.world_from_object.translation().allFinite() ||
          !p.world_from_object.rotation().coeffs().allFinite()) {
        msg << key << ".world_from_object is not finite";
        break;
      }
      std::string material_error;
      if (!p.material.Validate(&material_error)) {
        msg << key << "." << material_error;
        break;
      }
    }
    for (size_t i = 0; i < lights.size() && msg.str().empty(); ++i) {
      if (!(lights[i].intensity >= 0.0) || !(lights[i].falloff >= 0.0)) {
        msg << "scene.lights[" << i << "].intensity = " << lights[i].intensity
            << ", falloff = " << lights[i].falloff << "; must be >= 0";
      }
    }
    if (msg.str().empty()) return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

Scene MakeScene(ScenePreset preset, uint32_t seed) {
  switch (preset) {
    case ScenePreset::kRoom:
      return MakeRoom(seed, /*desk=*/false);
    case ScenePreset::kDesk:
      return MakeRoom(seed, /*desk=*/true);
    case ScenePreset::kCorridor:
      return MakeCorridor(seed);
    case ScenePreset::kHalfPlain:
      return MakeHalfPlainRoom(seed);
  }
  return MakeRoom(seed, false);
}

SceneRayCaster::SceneRayCaster(const Scene& scene) : scene_(scene) {
  prepared_.reserve(scene.primitives.size());
  for (const Primitive& prim : scene.primitives) {
    Prepared p;
    p.world_from_object_rotation = prim.world_from_object.RotationMatrix();
    p.object_from_world_rotation = p.world_from_object_rotation.transpose();
    p.translation = prim.world_from_object.translation();
    p.bound_center = p.translation;
    const double r = PrimitiveBoundRadius(prim) * (1.0 + 1e-6) + 1e-6;
    p.bound_radius = r;
    p.bound_radius_sq = r * r;
    prepared_.push_back(p);
  }
}

void SceneRayCaster::TestPrimitive(int i, const Vector3d& origin,
                                   const Vector3d& direction,
                                   double min_distance, double* best,
                                   int* best_index,
                                   Vector3d* best_normal_obj) const {
  const Prepared& p = prepared_[i];
  // Bounding-sphere rejection in world coordinates.
  const Vector3d oc = p.bound_center - origin;
  const double tca = oc.dot(direction);
  const double d2 = oc.squaredNorm() - tca * tca;
  if (d2 > p.bound_radius_sq) return;
  const double half = std::sqrt(p.bound_radius_sq - d2);
  if (tca + half <= min_distance || tca - half >= *best) return;
  const Vector3d o = p.object_from_world_rotation * (origin - p.translation);
  const Vector3d d = p.object_from_world_rotation * direction;
  double t;
  Vector3d n;
  if (IntersectObject(scene_.primitives[i], o, d, min_distance, *best, &t,
                      &n)) {
    *best = t;
    *best_index = i;
    *best_normal_obj = n;
  }
}

bool SceneRayCaster::FinishHit(const Vector3d& origin,
                               const Vector3d& direction, double best,
                               int best_index, const Vector3d& best_normal_obj,
                               RayHit* hit) const {
  if (best_index < 0) return false;
  const Prepared& p = prepared_[best_index];
  hit->distance = best;
  hit->primitive = best_index;
  hit->point_in_world = origin + best * direction;
  hit->normal_in_world = p.world_from_object_rotation * best_normal_obj;
  hit->point_in_object =
      p.object_from_world_rotation * (hit->point_in_world - p.translation);
  hit->uv = SurfaceUv(scene_.primitives[best_index], hit->point_in_object,
                      best_normal_obj);
  return true;
}

bool SceneRayCaster::Intersect(const Vector3d& origin,
                               const Vector3d& direction, double min_distance,
                               double max_distance, RayHit* hit) const {
  double best = max_distance;
  int best_index = -1;
  Vector3d best_normal_obj = Vector3d::UnitZ();
  for (size_t i = 0; i < prepared_.size(); ++i) {
    TestPrimitive(static_cast<int>(i), origin, direction, min_distance, &best,
                  &best_index, &best_normal_obj);
  }
  return FinishHit(origin, direction, best, best_index, best_normal_obj, hit);
}

bool SceneRayCaster::Intersect(const Vector3d& origin,
                               const Vector3d& direction, double min_distance,
                               double max_distance,
                               const std::vector<int>& candidates,
                               RayHit* hit) const {
  double best = max_distance;
  int best_index = -1;
  Vector3d best_normal_obj = Vector3d::UnitZ();
  for (int i : candidates) {
    TestPrimitive(i, origin, direction, min_distance, &best, &best_index,
                  &best_normal_obj);
  }
  return FinishHit(origin, direction, best, best_index, best_normal_obj, hit);
}

Vector3d SceneRayCaster::Shade(int primitive, const Vector3d& point_in_world,
                               const Vector3d& normal_in_world,
                               const Vector2d& uv,
                               const Vector3d& point_in_object) const {
  const Material& material = scene_.primitives[primitive].material;
  const Vector3d albedo = EvaluateMaterial(material, uv, point_in_object);
  if (!material.lit) return albedo.cwiseMin(1.0);
  double irradiance = scene_.ambient;
  for (const PointLight& light : scene_.lights) {
    const Vector3d to_light = light.position_in_world - point_in_world;
    const double d2 = to_light.squaredNorm();
    const double cos_theta = normal_in_world.dot(to_light) / std::sqrt(d2);
    if (cos_theta > 0.0) {
      irradiance += light.intensity * cos_theta / (1.0 + light.falloff * d2);
    }
  }
  return (albedo * irradiance).cwiseMin(1.0);
}

TriangleMesh BuildSceneMesh(const Scene& scene, double max_edge_m) {
  CHECK_GT(max_edge_m, 0.0);
  SceneRayCaster caster(scene);
  TriangleMesh mesh;
  for (size_t k = 0; k < scene.primitives.size(); ++k) {
    const int index = static_cast<int>(k);
    const Primitive& prim = scene.primitives[k];
    const Vector3d h = 0.5 * prim.size;
    switch (prim.type) {
      case PrimitiveType::kQuad:
        AddPatch(
            caster, index, Cells(prim.size.x(), max_edge_m),
            Cells(prim.size.y(), max_edge_m),
            [&](double s, double t) {
              return Vector3d((2 * s - 1) * h.x(), (2 * t - 1) * h.y(), 0.0);
            },
            [](double, double) { return Vector3d(Vector3d::UnitZ()); }, &mesh);
        break;
      case PrimitiveType::kBox:
        for (int axis = 0; axis < 3; ++axis) {
          for (int sign = -1; sign <= 1; sign += 2) {
            const int a = (axis + 1) % 3;
            const int b = (axis + 2) % 3;
            Vector3d n = Vector3d::Zero();
            n[axis] = sign;
            AddPatch(
                caster, index, Cells(prim.size[a], max_edge_m),
                Cells(prim.size[b], max_edge_m),
                [&](double s, double t) {
                  Vector3d p;
                  p[axis] = sign * h[axis];
                  p[a] = (2 * s - 1) * h[a];
                  p[b] = (2 * t - 1) * h[b];
                  return p;
                },
                [n](double, double) { return n; }, &mesh);
          }
        }
        break;
      case PrimitiveType::kCylinder: {
        const double r = prim.size.x();
        const int n_around = std::max(8, Cells(2 * M_PI * r, max_edge_m));
        AddPatch(
            caster, index, n_around, Cells(prim.size.z(), max_edge_m),
            [&](double s, double t) {
              const double phi = 2 * M_PI * s - M_PI;
              return Vector3d(r * std::cos(phi), r * std::sin(phi),
                              (2 * t - 1) * h.z());
            },
            [&](double s, double) {
              const double phi = 2 * M_PI * s - M_PI;
              return Vector3d(std::cos(phi), std::sin(phi), 0.0);
            },
            &mesh);
        for (int sign = -1; sign <= 1; sign += 2) {
          AddPatch(
              caster, index, n_around, Cells(r, max_edge_m),
              [&](double s, double t) {
                const double phi = 2 * M_PI * s - M_PI;
                return Vector3d(t * r * std::cos(phi), t * r * std::sin(phi),
                                sign * h.z());
              },
              [sign](double, double) { return Vector3d(0.0, 0.0, sign); },
              &mesh);
        }
        break;
      }
      case PrimitiveType::kSphere: {
        const double r = prim.size.x();
        const int n_around = std::max(8, Cells(2 * M_PI * r, max_edge_m));
        const int n_up = std::max(4, Cells(M_PI * r, max_edge_m));
        auto direction = [](double s, double t) {
          const double phi = 2 * M_PI * s - M_PI;
          const double theta = M_PI * t;
          return Vector3d(std::sin(theta) * std::cos(phi),
                          std::sin(theta) * std::sin(phi), -std::cos(theta));
        };
        AddPatch(
            caster, index, n_around, n_up,
            [&](double s, double t) { return Vector3d(r * direction(s, t)); },
            direction, &mesh);
        break;
      }
    }
  }
  return mesh;
}

}  // namespace bundle
