// Test fixtures: dense caches rendered from an analytic textured room, camera
// loops inside it, and pose-list errors (geometry only; the bundling problems
// built from them are in synthetic_bundle.h).
#ifndef TESTS_TESTING_DENSE_ROOM_H_
#define TESTS_TESTING_DENSE_ROOM_H_

#include <random>
#include <vector>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/dense_frame.h"
#include "libbundle/geometry/pose.h"

namespace bundle {
namespace testing {

// The 80x60 pinhole camera of the dense cache (PrimeSense defaults scaled).
CameraIntrinsics DenseCamera(int width = 80, int height = 60);

// Ray-casts the inside of an axis-aligned box [-half_size, half_size]^3 whose
// walls carry a smooth grey texture. Depth in metres, normals in the camera
// frame facing the camera, intensity in [0, 1], central-difference gradients
// (NaN on the border).
DenseFrame RenderRoom(const Pose3d& world_from_cam,
                      const CameraIntrinsics& camera, double half_size = 2.0);

// Poses on a small loop around the room centre, all looking down into one
// corner of the room (two walls and the floor in view), neighbouring frames
// overlapping: world_from_cam for each frame.
std::vector<Pose3d> LoopTrajectory(int num_poses, std::mt19937* rng);

// Largest camera-centre distance (m) and rotation angle (rad) between two
// pose lists.
double MaxPositionError(const std::vector<Pose3d>& a,
                        const std::vector<Pose3d>& b);
double MaxRotationError(const std::vector<Pose3d>& a,
                        const std::vector<Pose3d>& b);

}  // namespace testing
}  // namespace bundle

#endif  // TESTS_TESTING_DENSE_ROOM_H_
