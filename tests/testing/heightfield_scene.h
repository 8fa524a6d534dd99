// Analytic height-field scenes z = H(x, y) (world frame, metres) rendered
// into exact depth and textured grey images by ray marching, for the ICP and
// tracker tests (tests/libbundle/registration, tests/libbundle/tracking).
// The cameras look along +z at the surface.
#ifndef TESTS_TESTING_HEIGHTFIELD_SCENE_H_
#define TESTS_TESTING_HEIGHTFIELD_SCENE_H_

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"

namespace bundle {
namespace testing {

struct HeightField {
  // Surface depth z at (x, y), metres.
  std::function<double(double, double)> height;
  // Grey albedo in [0, 1] at (x, y); nullptr renders no colour.
  std::function<double(double, double)> albedo;
};

// 320x240 pinhole camera (the PrimeSense default at half resolution).
inline CameraIntrinsics TestCamera(int width = 320, int height = 240) {
  CameraIntrinsics camera;
  camera.width = width;
  camera.height = height;
  camera.fx = 525.0 * width / 640.0;
  camera.fy = 525.0 * height / 480.0;
  camera.cx = (319.5 + 0.5) * width / 640.0 - 0.5;
  camera.cy = (239.5 + 0.5) * height / 480.0 - 0.5;
  camera.name = "test";
  return camera;
}

// Depth (CV_32FC1 metres, 0 = no hit within max_depth) and colour (CV_8UC3
// grey, empty without albedo) seen from world_from_cam.
inline void RenderHeightField(const HeightField& scene,
                              const CameraIntrinsics& camera,
                              const Pose3d& world_from_cam, cv::Mat* depth,
                              cv::Mat* color, double max_depth = 4.0) {
  *depth = cv::Mat::zeros(camera.height, camera.width, CV_32FC1);
  if (color != nullptr) {
    *color = scene.albedo ? cv::Mat(camera.height, camera.width, CV_8UC3,
                                    cv::Scalar::all(0))
                          : cv::Mat();
  }
  const Vector3d origin = world_from_cam.translation();
  const Eigen::Matrix3d R = world_from_cam.RotationMatrix();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      // Ray with unit z in the camera: the parameter is the depth.
      const Vector3d ray_in_cam((u - camera.cx) / camera.fx,
                                (v - camera.cy) / camera.fy, 1.0);
      const Vector3d dir = R * ray_in_cam;
      auto f = [&](double t) {
        const Vector3d x = origin + t * dir;
        return x.z() - scene.height(x.x(), x.y());
      };
      double t0 = 0.5;
      if (f(t0) >= 0) continue;
      const double step = 0.01;
      double t1 = t0;
      bool hit = false;
      while (t1 < max_depth) {
        t1 = t0 + step;
        if (f(t1) >= 0) {
          hit = true;
          break;
        }
        t0 = t1;
      }
      if (!hit) continue;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (t0 + t1);
        (f(mid) < 0 ? t0 : t1) = mid;
      }
      const double t = 0.5 * (t0 + t1);
      depth->at<float>(v, u) = static_cast<float>(t);
      if (color != nullptr && scene.albedo) {
        const Vector3d x = origin + t * dir;
        const double a =
            std::min(1.0, std::max(0.0, scene.albedo(x.x(), x.y())));
        const uchar g = static_cast<uchar>(std::lround(255.0 * a));
        color->at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
      }
    }
  }
}

// Smooth bumps on a tilted floor 1.6 m away: constrains all six motions.
inline HeightField BumpyScene() {
  HeightField scene;
  scene.height = [](double x, double y) {
    struct Bump {
      double x, y, sigma, amplitude;
    };
    static const Bump kBumps[] = {
        {-0.3, -0.2, 0.18, -0.25}, {0.35, 0.1, 0.22, -0.2},
        {0.0, 0.35, 0.15, 0.15},   {-0.4, 0.4, 0.2, -0.15},
        {0.4, -0.4, 0.16, 0.12},   {0.05, -0.05, 0.1, -0.1}};
    double z = 1.6 + 0.15 * x - 0.1 * y;
    for (const Bump& b : kBumps) {
      const double d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
      z += b.amplitude * std::exp(-d2 / (2 * b.sigma * b.sigma));
    }
    return z;
  };
  scene.albedo = [](double x, double y) {
    return 0.5 + 0.25 * std::sin(23.0 * x) * std::sin(19.0 * y) +
           0.15 * std::sin(41.0 * x + 29.0 * y);
  };
  return scene;
}

// An egg-crate surface: curvature everywhere.
inline HeightField CurvedScene() {
  HeightField scene;
  scene.height = [](double x, double y) {
    return 1.4 + 0.08 * std::sin(6.0 * x + 0.3) * std::cos(5.0 * y) +
           0.3 * (x * x + y * y);
  };
  return scene;
}

// A fronto-parallel plane at 1 m with two narrow V grooves (one along y at
// x = 0.12, one along x at y = -0.08): only the grooves pin x, y and the
// rotation about z.
inline HeightField GroovedPlane(double groove_depth = 0.01,
                                double groove_half_width = 0.01) {
  HeightField scene;
  scene.height = [=](double x, double y) {
    auto groove = [&](double s) {
      return groove_depth *
             std::max(0.0, 1.0 - std::abs(s) / groove_half_width);
    };
    return 1.0 + groove(x - 0.12) + groove(y + 0.08);
  };
  return scene;
}

// A textured plane at 1.2 m: geometry leaves three motions free, texture
// pins them.
inline HeightField TexturedPlane() {
  HeightField scene;
  scene.height = [](double, double) { return 1.2; };
  scene.albedo = BumpyScene().albedo;
  return scene;
}

// The BumpyScene from the identity and from a small oblique motion (about
// 1.1 degrees and 1.4 cm), with colour: the frame pair of the ICP and
// tracker benchmarks. depth[0], color[0]: identity.
struct BenchmarkPair {
  cv::Mat depth[2];
  cv::Mat color[2];
};
inline BenchmarkPair RenderBenchmarkPair(const CameraIntrinsics& camera) {
  const Pose3d moved(Eigen::Quaterniond(Eigen::AngleAxisd(
                         0.02, Vector3d(0.3, -0.8, 0.5).normalized())),
                     Vector3d(0.01, -0.005, 0.008));
  BenchmarkPair pair;
  RenderHeightField(BumpyScene(), camera, Pose3d(), &pair.depth[0],
                    &pair.color[0]);
  RenderHeightField(BumpyScene(), camera, moved, &pair.depth[1],
                    &pair.color[1]);
  return pair;
}

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_TESTING_HEIGHTFIELD_SCENE_H_
