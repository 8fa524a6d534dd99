// Voxel-hashed truncated signed distance volume with colour (Nießner et al.,
// "Real-time 3D Reconstruction at Scale using Voxel Hashing", TOG 2013; the
// integration of BundleFusion, Dai et al., TOG 2017).
//
// Space is cut into blocks of 8x8x8 voxels; a hash map from integer block
// coordinates to blocks holds only the blocks near an observed surface, so
// memory grows with the surface seen, not with a bounding box.
//
// Geometry of the grid: voxel (i, j, k) has its sample point at
// voxel_size * (i, j, k) in world coordinates (metres); block (a, b, c) holds
// the voxels 8a..8a+7, 8b..8b+7, 8c..8c+7.
//
// Integration of a frame (depth d, pose world_from_cam):
//  1. Band: every valid pixel's ray segment between depths d - mu(d) and
//     d + mu(d), mu(d) = truncation + truncation_per_metre * d, is walked
//     through the block grid (3-D DDA); the blocks it touches are the frame's
//     band set (sorted by block coordinates, so the result is deterministic;
//     blocks more than 2^20 blocks from the origin are ignored).
//     Missing blocks of the band set are allocated, in that order.
//  2. Every voxel of every band block is projected into the frame (nearest
//     pixel); with depth d at that pixel and the voxel at depth z in the
//     camera, sdf = d - z (projective, along the optical axis). Voxels with
//     sdf < -mu(d) are not updated (they are hidden behind the surface);
//     others get the running weighted average of min(sdf, mu(d)) and of the
//     pixel colour, with the frame's depth-dependent weight w(d).
// De-integration walks the same band set and subtracts the same updates, so
// integrating and then de-integrating one frame restores every voxel to float
// precision, as long as max_weight was never reached (capping discards
// history). A voxel whose weight returns to zero is reset to the empty voxel.
#ifndef LIBBUNDLE_TSDF_TSDF_VOLUME_H_
#define LIBBUNDLE_TSDF_TSDF_VOLUME_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/eigen_types.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/util/enum_names.h"
#include "libbundle/util/status.h"

namespace bundle {

// How much one observation counts, as a function of its depth z (metres).
// Every scheme gives weight 1 at z = 1 m, so min_weight thresholds read as
// "observations at 1 m".
enum class TsdfWeighting {
  kConstant,            // w = 1.
  kInverseSquareDepth,  // w = 1 / z^2 (depth noise of structured light ~ z^2).
  // BundleFusion: w = max(1.5 * (1 - (z - min_depth) / (max_depth -
  // min_depth)), 1); near observations count up to 1.5 times.
  kBundleFusion,
};

inline constexpr EnumName<TsdfWeighting> kTsdfWeightingNames[] = {
    {TsdfWeighting::kConstant, "constant"},
    {TsdfWeighting::kInverseSquareDepth, "inverse_square_depth"},
    {TsdfWeighting::kBundleFusion, "bundlefusion"}};

// "constant", "inverse_square_depth", "bundlefusion".
const char* TsdfWeightingToString(TsdfWeighting weighting);
// Parses the names above; false for anything else.
bool TsdfWeightingFromString(const std::string& name, TsdfWeighting* weighting);

struct TsdfOptions {
  // Edge length of a voxel, metres (BundleFusion: 0.01; 0.004 for detail).
  double voxel_size = 0.01;
  // Truncation distance mu(d) = truncation + truncation_per_metre * d, metres,
  // d the observed depth in metres.
  double truncation = 0.06;
  double truncation_per_metre = 0.02;  // metres of truncation per metre depth
  // Depth range that is integrated, metres; pixels outside are ignored.
  double min_depth = 0.1;
  double max_depth = 3.0;
  // Per-observation weight as a function of depth.
  TsdfWeighting weighting = TsdfWeighting::kInverseSquareDepth;
  // Voxel weights are clamped to this (dimensionless, in observations at
  // 1 m). Once a voxel reaches it, Deintegrate no longer restores it exactly;
  // the default never binds in practice.
  double max_weight = 1e6;
  // Memory the blocks and their hash map may take, MiB (2^20 bytes); 0 =
  // DefaultTsdfMemoryBudgetMb(). Integrate refuses a frame whose new blocks
  // would pass it (InternalError naming the budget and the voxel size; the
  // volume is left as it was), so fine voxels fail with a message instead of
  // std::bad_alloc or the OOM killer.
  double max_memory_mb = 0.0;
  // Threads for integration (<= 0: all).
  int num_threads = 0;

  // Truncation at observed depth `depth` (metres).
  double TruncationAt(double depth) const {
    return truncation + truncation_per_metre * depth;
  }
  // Weight of one observation at depth `depth` (metres).
  double WeightAt(double depth) const;

  // max_memory_mb, or the default when it is 0, in bytes.
  int64_t MemoryBudgetBytes() const;

  // Keys are named "tsdf.<field>", e.g. "tsdf.voxel_size = -1; must be > 0".
  // voxel_size must also be >= max_depth / kTsdfMaxVoxelsPerDepth:
  // finer voxels resolve nothing a depth camera measures and only make
  // integration and meshing run for hours.
  bool Validate(std::string* error) const;
};

// voxel_size >= max_depth / kTsdfMaxVoxelsPerDepth (0.3 mm at 3 m).
constexpr double kTsdfMaxVoxelsPerDepth = 1e4;

// The default TSDF memory budget: half of the memory available now
// (MemAvailable of /proc/meminfo; else half of the physical memory), MiB.
double DefaultTsdfMemoryBudgetMb();

// Bytes one allocated block costs (voxels, hash map node, block pointer).
int64_t TsdfBytesPerBlock();

struct TsdfVoxel {
  float sdf = 0.0f;     // truncated signed distance, metres (> 0 in front)
  float weight = 0.0f;  // accumulated observation weight; 0 = unobserved
  Vector3f color = Vector3f::Zero();  // weighted mean RGB, 0..255
};

constexpr int kTsdfBlockSize = 8;  // voxels per block edge
constexpr int kTsdfVoxelsPerBlock =
    kTsdfBlockSize * kTsdfBlockSize * kTsdfBlockSize;

struct TsdfBlock {
  Vector3i index = Vector3i::Zero();  // block coordinates
  // Voxel (x, y, z) of the block (0..7 each) at x + 8 * (y + 8 * z).
  std::array<TsdfVoxel, kTsdfVoxelsPerBlock> voxels;

  static int LinearIndex(int x, int y, int z) {
    return x + kTsdfBlockSize * (y + kTsdfBlockSize * z);
  }
};

struct Vector3iHash {
  size_t operator()(const Vector3i& v) const {
    return static_cast<size_t>(v.x()) * 73856093u ^
           static_cast<size_t>(v.y()) * 19349669u ^
           static_cast<size_t>(v.z()) * 83492791u;
  }
};

struct TsdfStats {
  int64_t num_blocks = 0;
  int64_t num_voxels = 0;           // num_blocks * 512
  int64_t num_observed_voxels = 0;  // weight > 0
  // Memory of blocks plus the hash map (nodes and buckets), bytes.
  int64_t bytes = 0;
  int64_t num_integrated_frames = 0;  // Integrate minus Deintegrate calls
};

// Counts of one Integrate / Deintegrate call.
struct TsdfIntegrationSummary {
  int64_t num_band_blocks = 0;       // blocks in the frame's band set
  int64_t num_allocated_blocks = 0;  // of which new
  int64_t num_updated_voxels = 0;
  double seconds = 0.0;
};

// A frame made ready for integration by TsdfVolume::Prepare: everything an
// integration computes from the images and poses before it touches the
// volume. Frames can be prepared concurrently (Prepare is const) and fused
// together by IntegrateFrames. Filled by Prepare; read it, do not edit it.
struct TsdfFrame {
  // Per pixel (row-major, camera.width x camera.height): the depth that is
  // integrated (metres; 0 = none) and its observation weight w(d).
  std::vector<float> depth;
  std::vector<float> weight;
  cv::Mat color;  // CV_8UC3 BGR sharing the caller's pixels, or empty
  CameraIntrinsics camera;
  Pose3d cam_from_world;  // the depth camera
  // The colour camera, when it is not the depth camera.
  std::optional<Pose3d> color_from_world;
  bool deintegrate = false;
  // Blocks of the truncation band, sorted (step 1 of the header comment).
  std::vector<Vector3i> band;
  double seconds = 0.0;  // time Prepare took
};

// Const methods may run concurrently with each other; Integrate, Deintegrate,
// AllocateBlock, FreeEmptyBlocks and Clear need exclusive access (they
// parallelise internally through ParallelFor).
class TsdfVolume {
 public:
  // CHECK-fails when options.Validate fails (validate configs before).
  explicit TsdfVolume(const TsdfOptions& options);

  TsdfVolume(const TsdfVolume&) = delete;
  TsdfVolume& operator=(const TsdfVolume&) = delete;
  TsdfVolume(TsdfVolume&&) = default;
  TsdfVolume& operator=(TsdfVolume&&) = default;

  // Fuses one frame. depth: CV_32FC1 metres, 0 or non-finite = invalid,
  // camera.width x camera.height. color: CV_8UC3 BGR of the same size, or
  // empty (voxel colours are then left as they are). camera: pinhole
  // (undistorted images). InvalidArgument on mismatched types or sizes;
  // InternalError when the frame's new blocks would pass the memory budget
  // (nothing is changed then); Cancelled("interrupted by SIGTERM during TSDF
  // integration") when a signal arrives (interrupt.h; the volume is then
  // partly updated and should be dropped).
  Status Integrate(const cv::Mat& depth, const cv::Mat& color,
                   const CameraIntrinsics& camera, const Pose3d& world_from_cam,
                   TsdfIntegrationSummary* summary = nullptr);
  // The same for a frame whose depth and colour images were taken from
  // different poses (sensor asynchrony, depth_timing.h; registered images of
  // one pinhole `camera`): the sdf comes from the depth at
  // world_from_depth_cam as above; a voxel's colour is the pixel nearest to
  // its projection into the colour camera at world_from_color_cam, or, where
  // that falls outside the colour image, the colour at its depth pixel (as
  // the call above). There is no occlusion test in the colour camera: for
  // the millimetres of motion between the two images what the cameras see
  // differs only by that parallax (about a pixel at the edges of near
  // objects). With both poses equal this is exactly the call above.
  Status Integrate(const cv::Mat& depth, const cv::Mat& color,
                   const CameraIntrinsics& camera,
                   const Pose3d& world_from_depth_cam,
                   const Pose3d& world_from_color_cam,
                   TsdfIntegrationSummary* summary = nullptr);
  // Removes a frame fused before with exactly the same arguments (e.g. to
  // re-integrate it at a corrected pose).
  Status Deintegrate(const cv::Mat& depth, const cv::Mat& color,
                     const CameraIntrinsics& camera,
                     const Pose3d& world_from_cam,
                     TsdfIntegrationSummary* summary = nullptr);
  Status Deintegrate(const cv::Mat& depth, const cv::Mat& color,
                     const CameraIntrinsics& camera,
                     const Pose3d& world_from_depth_cam,
                     const Pose3d& world_from_color_cam,
                     TsdfIntegrationSummary* summary = nullptr);

  // Checks a frame as Integrate does (InvalidArgument on bad images) and
  // prepares it into *frame (its buffers are reused): integration
  // (deintegrate false) or de-integration of depth at world_from_depth_cam,
  // colour at *world_from_color_cam (nullptr: the depth camera). Runs on
  // options().num_threads threads; may run concurrently with other const
  // methods and Prepare calls.
  Status Prepare(const cv::Mat& depth, const cv::Mat& color,
                 const CameraIntrinsics& camera,
                 const Pose3d& world_from_depth_cam,
                 const Pose3d* world_from_color_cam, bool deintegrate,
                 TsdfFrame* frame) const;
  // Fuses prepared frames in order, with the bits of fusing them one by one
  // (Integrate calls this with one frame): blocks are allocated frame after
  // frame, then every block applies its frames in order while the blocks run
  // in parallel, so a batch of frames keeps all threads busy. When frames[k]
  // would pass the memory budget, frames[0, k) are fused and its
  // InternalError returned; *num_fused (when non-null) is the number of
  // frames fused. summaries (when non-null) gets one entry per fused frame.
  // Cancelled on a signal, as Integrate.
  Status IntegrateFrames(
      const std::vector<const TsdfFrame*>& frames,
      std::vector<TsdfIntegrationSummary>* summaries = nullptr,
      size_t* num_fused = nullptr);

  // The block with coordinates `block_index`, allocated (empty voxels) if
  // missing: for building volumes directly (tests, loading). Pointers stay
  // valid until FreeEmptyBlocks or Clear.
  TsdfBlock* AllocateBlock(const Vector3i& block_index);

  // Frees blocks whose voxels all have weight 0 (e.g. after de-integration);
  // returns how many. Keeps the order of the remaining blocks.
  int64_t FreeEmptyBlocks();
  void Clear();

  TsdfStats Stats() const;
  const TsdfOptions& options() const { return options_; }
  double voxel_size() const { return options_.voxel_size; }

  // Blocks in allocation order (deterministic for given inputs).
  int64_t num_blocks() const { return static_cast<int64_t>(blocks_.size()); }
  const TsdfBlock& block(int64_t i) const { return *blocks_[i]; }
  // nullptr when the block is not allocated.
  const TsdfBlock* FindBlock(const Vector3i& block_index) const;
  // The voxel with global voxel coordinates `voxel_index`; nullptr when its
  // block is not allocated.
  const TsdfVoxel* FindVoxel(const Vector3i& voxel_index) const;

  // Trilinear interpolation of sdf (metres) at a world point. False when any
  // of the 8 surrounding voxels is missing or has weight < min_weight.
  bool InterpolateSdf(const Vector3d& point_in_world, double min_weight,
                      double* sdf) const;
  // Trilinear sdf and colour (RGB 0..255) at a world point.
  bool InterpolateSdfAndColor(const Vector3d& point_in_world, double min_weight,
                              double* sdf, Vector3d* color) const;
  // Gradient of the trilinear sdf by central differences (step one voxel);
  // points from the inside (sdf < 0) to the outside. False when a sample is
  // unavailable.
  bool SdfGradient(const Vector3d& point_in_world, double min_weight,
                   Vector3d* gradient) const;

  // Block holding a voxel, and the voxel's position inside it.
  static Vector3i BlockOfVoxel(const Vector3i& voxel_index);

 private:
  // world_from_color_cam: nullptr = the colour is taken at world_from_cam.
  Status Update(const cv::Mat& depth, const cv::Mat& color,
                const CameraIntrinsics& camera, const Pose3d& world_from_cam,
                const Pose3d* world_from_color_cam, bool deintegrate,
                TsdfIntegrationSummary* summary);
  // Allocates the missing blocks of frame.band (in band order; none when
  // de-integrating) and lists the frame's blocks (indices into blocks_) in
  // *blocks; InternalError, changing nothing, past the memory budget.
  Status AllocateBand(const TsdfFrame& frame, std::vector<int64_t>* blocks,
                      int64_t* num_allocated);
  // Sorted, unique blocks touched by the truncation band of the frame;
  // pixel_depth: camera.width x camera.height, row-major, metres of the
  // pixels that are integrated, 0 elsewhere.
  std::vector<Vector3i> BandBlocks(const float* pixel_depth,
                                   const CameraIntrinsics& camera,
                                   const Pose3d& world_from_cam) const;
  TsdfBlock* FindMutableBlock(const Vector3i& block_index);

  TsdfOptions options_;
  std::vector<std::unique_ptr<TsdfBlock>> blocks_;
  std::unordered_map<Vector3i, int64_t, Vector3iHash> block_map_;
  int64_t num_integrated_frames_ = 0;
  int64_t memory_budget_bytes_ = 0;  // options_.MemoryBudgetBytes()
  TsdfFrame scratch_frame_;          // Update's, kept between frames
};

}  // namespace bundle

#endif  // LIBBUNDLE_TSDF_TSDF_VOLUME_H_
