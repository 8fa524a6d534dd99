#include "libbundle/tsdf/tsdf_volume.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "libbundle/tsdf/internal/band_cells.h"
#include "libbundle/tsdf/internal/voxel_update.h"
#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

int FloorDiv(int value, int divisor) {
  return value >= 0 ? value / divisor : -((-value + divisor - 1) / divisor);
}

void SortUnique(std::vector<uint64_t>* keys) {
  std::sort(keys->begin(), keys->end());
  keys->erase(std::unique(keys->begin(), keys->end()), keys->end());
}

bool ValidDepth(float d, const TsdfOptions& options) {
  return std::isfinite(d) && d > 0.0f && d >= options.min_depth &&
         d <= options.max_depth;
}

// Gathers the 8 voxels around continuous grid position `grid` (voxel units)
// and the trilinear weights; false if one is missing or under min_weight.
bool GatherCorners(const TsdfVolume& volume, const Vector3d& grid,
                   double min_weight, const TsdfVoxel* corners[8],
                   double weights[8]) {
  const Vector3i base(static_cast<int>(std::floor(grid.x())),
                      static_cast<int>(std::floor(grid.y())),
                      static_cast<int>(std::floor(grid.z())));
  const Vector3d f = grid - base.cast<double>();
  const Vector3i block_index = TsdfVolume::BlockOfVoxel(base);
  const Vector3i local = base - kTsdfBlockSize * block_index;
  const bool same_block = local.x() < kTsdfBlockSize - 1 &&
                          local.y() < kTsdfBlockSize - 1 &&
                          local.z() < kTsdfBlockSize - 1;
  const TsdfBlock* block = same_block ? volume.FindBlock(block_index) : nullptr;
  if (same_block && block == nullptr) return false;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1;
    const int dy = (c >> 1) & 1;
    const int dz = (c >> 2) & 1;
    const TsdfVoxel* voxel =
        same_block ? &block->voxels[TsdfBlock::LinearIndex(
                         local.x() + dx, local.y() + dy, local.z() + dz)]
                   : volume.FindVoxel(base + Vector3i(dx, dy, dz));
    if (voxel == nullptr || voxel->weight <= 0.0f ||
        voxel->weight < min_weight) {
      return false;
    }
    corners[c] = voxel;
    weights[c] = (dx ? f.x() : 1.0 - f.x()) * (dy ? f.y() : 1.0 - f.y()) *
                 (dz ? f.z() : 1.0 - f.z());
  }
  return true;
}

}  // namespace

const char* TsdfWeightingToString(TsdfWeighting weighting) {
  return EnumToName(kTsdfWeightingNames, weighting);
}

bool TsdfWeightingFromString(const std::string& name,
                             TsdfWeighting* weighting) {
  return EnumFromName(kTsdfWeightingNames, name, weighting);
}

double TsdfOptions::WeightAt(double depth) const {
  switch (weighting) {
    case TsdfWeighting::kConstant:
      return 1.0;
    case TsdfWeighting::kInverseSquareDepth:
      return 1.0 / (depth * depth);
    case TsdfWeighting::kBundleFusion: {
      const double t = (depth - min_depth) / (max_depth - min_depth);
      return std::max(1.5 * (1.0 - t), 1.0);
    }
  }
  return 1.0;
}

bool TsdfOptions::Validate(std::string* error) const {
  std::ostringstream out;
  auto fail = [&](const char* key, double value, const std::string& rule) {
    out << "tsdf." << key << " = " << value << "; " << rule;
    if (error != nullptr) *error = out.str();
    return false;
  };
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
    return fail("voxel_size", voxel_size, "must be > 0");
  }
  if (voxel_size * kTsdfMaxVoxelsPerDepth < max_depth) {
    std::ostringstream rule;
    rule << "must be >= tsdf.max_depth / " << kTsdfMaxVoxelsPerDepth << " ("
         << max_depth / kTsdfMaxVoxelsPerDepth
         << " m): finer voxels resolve nothing a depth camera measures";
    return fail("voxel_size", voxel_size, rule.str());
  }
  if (!(max_memory_mb >= 0.0) || !std::isfinite(max_memory_mb)) {
    return fail("max_memory_mb", max_memory_mb,
                "must be >= 0 (0 = half of the available memory)");
  }
  if (!(truncation > 0.0) || !std::isfinite(truncation)) {
    return fail("truncation", truncation, "must be > 0");
  }
  if (truncation < voxel_size) {
    std::ostringstream rule;
    rule << "must be >= tsdf.voxel_size (" << voxel_size << ")";
    return fail("truncation", truncation, rule.str());
  }
  if (!(truncation_per_metre >= 0.0) || !std::isfinite(truncation_per_metre)) {
    return fail("truncation_per_metre", truncation_per_metre, "must be >= 0");
  }
  if (!(min_depth >= 0.0) || !std::isfinite(min_depth)) {
    return fail("min_depth", min_depth, "must be >= 0");
  }
  if (!(max_depth > min_depth) || !std::isfinite(max_depth)) {
    std::ostringstream rule;
    rule << "must be > tsdf.min_depth (" << min_depth << ")";
    return fail("max_depth", max_depth, rule.str());
  }
  if (weighting == TsdfWeighting::kInverseSquareDepth && !(min_depth > 0.0)) {
    return fail("min_depth", min_depth,
                "must be > 0 with tsdf.weighting = inverse_square_depth");
  }
  if (!(max_weight > 0.0) || std::isnan(max_weight)) {
    return fail("max_weight", max_weight, "must be > 0");
  }
  return true;
}

double DefaultTsdfMemoryBudgetMb() {
  constexpr double kMb = 1024.0 * 1024.0;
  std::ifstream meminfo("/proc/meminfo");
  std::string name;
  double kb = 0.0;
  std::string unit;
  while (meminfo >> name >> kb >> unit) {
    if (name == "MemAvailable:") return 0.5 * kb * 1024.0 / kMb;
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page_size > 0) {
    return 0.5 * static_cast<double>(pages) * page_size / kMb;
  }
  return 4096.0;  // unknown machine: 4 GiB
}

int64_t TsdfBytesPerBlock() {
  // Block, its unique_ptr slot, hash node (key, value, next, cached hash) and
  // about one bucket.
  return static_cast<int64_t>(
      sizeof(TsdfBlock) + sizeof(std::unique_ptr<TsdfBlock>) +
      sizeof(std::pair<const Vector3i, int64_t>) + 3 * sizeof(void*));
}

int64_t TsdfOptions::MemoryBudgetBytes() const {
  const double mb =
      max_memory_mb > 0.0 ? max_memory_mb : DefaultTsdfMemoryBudgetMb();
  return static_cast<int64_t>(
      std::min(mb * 1024.0 * 1024.0,
               static_cast<double>(std::numeric_limits<int64_t>::max() / 2)));
}

TsdfVolume::TsdfVolume(const TsdfOptions& options)
    : options_(options), memory_budget_bytes_(options.MemoryBudgetBytes()) {
  std::string error;
  CHECK(options_.Validate(&error)) << error;
}

Vector3i TsdfVolume::BlockOfVoxel(const Vector3i& voxel_index) {
  return Vector3i(FloorDiv(voxel_index.x(), kTsdfBlockSize),
                  FloorDiv(voxel_index.y(), kTsdfBlockSize),
                  FloorDiv(voxel_index.z(), kTsdfBlockSize));
}

const TsdfBlock* TsdfVolume::FindBlock(const Vector3i& block_index) const {
  const auto it = block_map_.find(block_index);
  return it == block_map_.end() ? nullptr : blocks_[it->second].get();
}

TsdfBlock* TsdfVolume::FindMutableBlock(const Vector3i& block_index) {
  const auto it = block_map_.find(block_index);
  return it == block_map_.end() ? nullptr : blocks_[it->second].get();
}

TsdfBlock* TsdfVolume::AllocateBlock(const Vector3i& block_index) {
  TsdfBlock* block = FindMutableBlock(block_index);
  if (block != nullptr) return block;
  blocks_.push_back(std::make_unique<TsdfBlock>());
  block = blocks_.back().get();
  block->index = block_index;
  block_map_.emplace(block_index, static_cast<int64_t>(blocks_.size()) - 1);
  return block;
}

const TsdfVoxel* TsdfVolume::FindVoxel(const Vector3i& voxel_index) const {
  const Vector3i block_index = BlockOfVoxel(voxel_index);
  const TsdfBlock* block = FindBlock(block_index);
  if (block == nullptr) return nullptr;
  const Vector3i local = voxel_index - kTsdfBlockSize * block_index;
  return &block
              ->voxels[TsdfBlock::LinearIndex(local.x(), local.y(), local.z())];
}

bool TsdfVolume::InterpolateSdf(const Vector3d& point_in_world,
                                double min_weight, double* sdf) const {
  const TsdfVoxel* corners[8];
  double weights[8];
  if (!GatherCorners(*this, point_in_world / options_.voxel_size, min_weight,
                     corners, weights)) {
    return false;
  }
  double value = 0.0;
  for (int c = 0; c < 8; ++c) value += weights[c] * corners[c]->sdf;
  *sdf = value;
  return true;
}

bool TsdfVolume::InterpolateSdfAndColor(const Vector3d& point_in_world,
                                        double min_weight, double* sdf,
                                        Vector3d* color) const {
  const TsdfVoxel* corners[8];
  double weights[8];
  if (!GatherCorners(*this, point_in_world / options_.voxel_size, min_weight,
                     corners, weights)) {
    return false;
  }
  double value = 0.0;
  Vector3d rgb = Vector3d::Zero();
  for (int c = 0; c < 8; ++c) {
    value += weights[c] * corners[c]->sdf;
    rgb += weights[c] * corners[c]->color.cast<double>();
  }
  *sdf = value;
  *color = rgb;
  return true;
}

bool TsdfVolume::SdfGradient(const Vector3d& point_in_world, double min_weight,
                             Vector3d* gradient) const {
  const double h = options_.voxel_size;
  for (int axis = 0; axis < 3; ++axis) {
    Vector3d offset = Vector3d::Zero();
    offset[axis] = h;
    double plus = 0.0;
    double minus = 0.0;
    if (!InterpolateSdf(point_in_world + offset, min_weight, &plus) ||
        !InterpolateSdf(point_in_world - offset, min_weight, &minus)) {
      return false;
    }
    (*gradient)[axis] = (plus - minus) / (2.0 * h);
  }
  return true;
}

std::vector<Vector3i> TsdfVolume::BandBlocks(
    const float* pixel_depth, const CameraIntrinsics& camera,
    const Pose3d& world_from_cam) const {
  // Block cells in continuous coordinates: a world point p belongs to the
  // block of its nearest voxel, floor((p / voxel_size + 0.5) / 8).
  const double to_block = 1.0 / (options_.voxel_size * kTsdfBlockSize);
  const double half_voxel_in_blocks = 0.5 / kTsdfBlockSize;
  const Matrix3d rotation = world_from_cam.RotationMatrix();
  const Vector3d translation = world_from_cam.translation();
  // Rows in strips of a fixed height (the result does not depend on it:
  // every strip's cells are merged and sorted); a strip shares its cache of
  // recent cells, since a block spans tens of rows.
  constexpr int64_t kStripRows = 8;
  const int64_t num_strips = NumBlocks(0, camera.height, kStripRows);
  // The ray's x per column (the same division for every row).
  std::vector<double> ray_x(camera.width);
  for (int u = 0; u < camera.width; ++u) ray_x[u] = (u - camera.cx) / camera.fx;
  internal::BandGeometry geometry;
  geometry.rotation = rotation;
  geometry.to_block = to_block;
  geometry.translation_in_grid =
      translation * to_block + Vector3d::Constant(half_voxel_in_blocks);
  geometry.truncation = options_.truncation;
  geometry.truncation_per_metre = options_.truncation_per_metre;
  std::vector<std::vector<uint64_t>> strips(num_strips);
  auto add_strip = [&](int64_t first_row, int64_t end_row, int64_t strip) {
    if (InterruptSignal() != 0) return;  // the caller reports it
    std::vector<uint64_t>& keys = strips[strip];
    internal::CellCollector cells(&keys);
    for (int64_t v = first_row; v < end_row; ++v) {
      internal::AddRowCells(pixel_depth + v * camera.width, camera.width,
                            ray_x.data(), (v - camera.cy) / camera.fy, geometry,
                            &cells);
    }
    SortUnique(&keys);
  };
  ParallelForBlocks(0, camera.height, kStripRows, options_.num_threads,
                    add_strip);
  std::vector<uint64_t> keys;
  size_t total = 0;
  for (const auto& strip : strips) total += strip.size();
  keys.reserve(total);
  for (const auto& strip : strips) {
    keys.insert(keys.end(), strip.begin(), strip.end());
  }
  SortUnique(&keys);
  std::vector<Vector3i> band(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    band[i] = internal::UnpackCell(keys[i]);
  }
  return band;
}

Status TsdfVolume::Integrate(const cv::Mat& depth, const cv::Mat& color,
                             const CameraIntrinsics& camera,
                             const Pose3d& world_from_cam,
                             TsdfIntegrationSummary* summary) {
  return Update(depth, color, camera, world_from_cam,
                /*world_from_color_cam=*/nullptr, /*deintegrate=*/false,
                summary);
}

Status TsdfVolume::Integrate(const cv::Mat& depth, const cv::Mat& color,
                             const CameraIntrinsics& camera,
                             const Pose3d& world_from_depth_cam,
                             const Pose3d& world_from_color_cam,
                             TsdfIntegrationSummary* summary) {
  return Update(depth, color, camera, world_from_depth_cam,
                &world_from_color_cam, /*deintegrate=*/false, summary);
}

Status TsdfVolume::Deintegrate(const cv::Mat& depth, const cv::Mat& color,
                               const CameraIntrinsics& camera,
                               const Pose3d& world_from_cam,
                               TsdfIntegrationSummary* summary) {
  return Update(depth, color, camera, world_from_cam,
                /*world_from_color_cam=*/nullptr, /*deintegrate=*/true,
                summary);
}

Status TsdfVolume::Deintegrate(const cv::Mat& depth, const cv::Mat& color,
                               const CameraIntrinsics& camera,
                               const Pose3d& world_from_depth_cam,
                               const Pose3d& world_from_color_cam,
                               TsdfIntegrationSummary* summary) {
  return Update(depth, color, camera, world_from_depth_cam,
                &world_from_color_cam, /*deintegrate=*/true, summary);
}

Status TsdfVolume::Prepare(const cv::Mat& depth, const cv::Mat& color,
                           const CameraIntrinsics& camera,
                           const Pose3d& world_from_depth_cam,
                           const Pose3d* world_from_color_cam, bool deintegrate,
                           TsdfFrame* frame) const {
  Timer timer;
  const char* what = deintegrate ? "TSDF de-integration" : "TSDF integration";
  if (depth.empty() || depth.type() != CV_32FC1) {
    return InvalidArgument(std::string(what) +
                           ": depth must be a non-empty CV_32FC1 image "
                           "(metres)");
  }
  if (depth.cols != camera.width || depth.rows != camera.height) {
    std::ostringstream out;
    out << what << ": depth is " << depth.cols << "x" << depth.rows
        << " but the camera is " << camera.width << "x" << camera.height;
    return InvalidArgument(out.str());
  }
  const bool use_color = !color.empty();
  if (use_color && (color.type() != CV_8UC3 || color.size() != depth.size())) {
    std::ostringstream out;
    out << what << ": colour must be CV_8UC3 (BGR) of the depth's size "
        << depth.cols << "x" << depth.rows << ", got " << color.cols << "x"
        << color.rows << " with " << color.channels() << " channels";
    return InvalidArgument(out.str());
  }
  std::string camera_error;
  if (!camera.Validate(&camera_error)) {
    return InvalidArgument(std::string(what) + ": " + camera_error);
  }
  // Per-pixel depth (0 where it is not integrated) and weight, once per
  // frame instead of once per ray and per voxel.
  const int num_pixels = depth.rows * depth.cols;
  frame->depth.resize(num_pixels);
  frame->weight.resize(num_pixels);
  ParallelForBlocks(
      0, depth.rows, 16, options_.num_threads,
      [&](int64_t first_row, int64_t end_row, int64_t) {
        for (int64_t v = first_row; v < end_row; ++v) {
          const float* depth_row = depth.ptr<float>(static_cast<int>(v));
          float* d_out = frame->depth.data() + v * depth.cols;
          float* w_out = frame->weight.data() + v * depth.cols;
          for (int u = 0; u < depth.cols; ++u) {
            const float d = depth_row[u];
            const bool valid = ValidDepth(d, options_);
            d_out[u] = valid ? d : 0.0f;
            w_out[u] = valid ? static_cast<float>(options_.WeightAt(d)) : 0.0f;
          }
        }
      });
  frame->color = color;
  frame->camera = camera;
  frame->cam_from_world = world_from_depth_cam.Inverse();
  frame->color_from_world.reset();
  if (use_color && world_from_color_cam != nullptr) {
    frame->color_from_world = world_from_color_cam->Inverse();
  }
  frame->deintegrate = deintegrate;
  frame->band = BandBlocks(frame->depth.data(), camera, world_from_depth_cam);
  frame->seconds = timer.ElapsedSeconds();
  return CheckInterrupt(std::string("during ") + what);
}

Status TsdfVolume::AllocateBand(const TsdfFrame& frame,
                                std::vector<int64_t>* blocks,
                                int64_t* num_allocated) {
  blocks->clear();
  *num_allocated = 0;
  if (frame.deintegrate) {
    for (const Vector3i& index : frame.band) {
      const auto it = block_map_.find(index);
      // Nothing was integrated where no block is.
      if (it != block_map_.end()) blocks->push_back(it->second);
    }
    return Status::Ok();
  }
  int64_t num_new = 0;
  for (const Vector3i& index : frame.band) {
    if (FindBlock(index) == nullptr) ++num_new;
  }
  const int64_t needed = (num_blocks() + num_new) * TsdfBytesPerBlock();
  if (num_new > 0 && needed > memory_budget_bytes_) {
    std::ostringstream out;
    out << "TSDF integration: the TSDF would need "
        << FormatDouble(needed / (1024.0 * 1024.0), 4) << " MiB ("
        << num_blocks() << " + " << num_new << " blocks of "
        << kTsdfVoxelsPerBlock
        << " voxels) at tsdf.voxel_size = " << FormatDouble(options_.voxel_size)
        << " m, past its memory budget tsdf.max_memory_mb = "
        << FormatDouble(memory_budget_bytes_ / (1024.0 * 1024.0), 6)
        << (options_.max_memory_mb > 0.0 ? ""
                                         : " (half of the available memory)")
        << "; use a coarser tsdf.voxel_size or a larger tsdf.max_memory_mb";
    return InternalError(out.str());
  }
  // Allocation in band order keeps block order independent of threads.
  for (const Vector3i& index : frame.band) {
    const auto it = block_map_.find(index);
    if (it != block_map_.end()) {
      blocks->push_back(it->second);
      continue;
    }
    AllocateBlock(index);
    blocks->push_back(num_blocks() - 1);
    ++*num_allocated;
  }
  return Status::Ok();
}

namespace {

// What UpdateBlock needs of one prepared frame, the same for all its blocks.
struct FrameGeometry {
  internal::FrameUpdate update;
  Matrix3d rotation;  // cam_from_world
  Vector3d translation;
  Matrix3d color_rotation;  // color_from_world (= cam_from_world without one)
  Vector3d color_translation;
};

FrameGeometry GeometryOf(const TsdfFrame& frame, const TsdfOptions& options) {
  FrameGeometry g;
  const bool use_color = !frame.color.empty();
  g.rotation = frame.cam_from_world.RotationMatrix();
  g.translation = frame.cam_from_world.translation();
  const Pose3d& color_from_world =
      frame.color_from_world ? *frame.color_from_world : frame.cam_from_world;
  g.color_rotation = color_from_world.RotationMatrix();
  g.color_translation = color_from_world.translation();
  internal::FrameUpdate& u = g.update;
  u.depth = frame.depth.data();
  u.weight = frame.weight.data();
  u.color = use_color ? frame.color.data : nullptr;
  u.color_step = use_color ? static_cast<int>(frame.color.step[0]) : 0;
  u.cols = frame.camera.width;
  u.fx = static_cast<float>(frame.camera.fx);
  u.fy = static_cast<float>(frame.camera.fy);
  u.cx = static_cast<float>(frame.camera.cx);
  u.cy = static_cast<float>(frame.camera.cy);
  // Pixel centres round to 0 .. cols-1: pu in (-0.5, cols - 0.5).
  u.max_u = static_cast<float>(frame.camera.width) - 0.5f;
  u.max_v = static_cast<float>(frame.camera.height) - 0.5f;
  u.truncation = static_cast<float>(options.truncation);
  u.truncation_per_metre = static_cast<float>(options.truncation_per_metre);
  u.max_weight = static_cast<float>(
      std::min<double>(options.max_weight, std::numeric_limits<float>::max()));
  u.separate_color = use_color && frame.color_from_world.has_value();
  u.deintegrate = frame.deintegrate;
  return g;
}

// Camera coordinates of a block's voxels, stepped per axis (float:
// micrometres of rounding at tens of metres).
internal::BlockInCamera BlockIn(const Matrix3d& rotation,
                                const Vector3d& translation,
                                const Vector3i& block_index,
                                double voxel_size) {
  const Vector3i origin = kTsdfBlockSize * block_index;
  internal::BlockInCamera in;
  in.corner = (rotation * (voxel_size * origin.cast<double>()) + translation)
                  .cast<float>();
  in.step_x = (voxel_size * rotation.col(0)).cast<float>();
  in.step_y = (voxel_size * rotation.col(1)).cast<float>();
  in.step_z = (voxel_size * rotation.col(2)).cast<float>();
  return in;
}

}  // namespace

Status TsdfVolume::IntegrateFrames(
    const std::vector<const TsdfFrame*>& frames,
    std::vector<TsdfIntegrationSummary>* summaries, size_t* num_fused) {
  Timer timer;
  // Blocks of each frame, allocated frame after frame.
  std::vector<std::vector<int64_t>> frame_blocks(frames.size());
  std::vector<int64_t> num_allocated(frames.size(), 0);
  Status status;
  size_t fused = 0;
  for (; fused < frames.size(); ++fused) {
    status = AllocateBand(*frames[fused], &frame_blocks[fused],
                          &num_allocated[fused]);
    if (!status.ok()) break;
  }
  // (block, frame) pairs grouped by block, frames in order within a group.
  std::vector<std::pair<int64_t, int32_t>> work;
  for (size_t f = 0; f < fused; ++f) {
    for (int64_t b : frame_blocks[f]) {
      work.emplace_back(b, static_cast<int32_t>(f));
    }
  }
  std::stable_sort(work.begin(), work.end(), [](const auto& a, const auto& b) {
    return a.first < b.first;
  });
  std::vector<size_t> group_begin;
  for (size_t e = 0; e < work.size(); ++e) {
    if (e == 0 || work[e].first != work[e - 1].first) group_begin.push_back(e);
  }
  group_begin.push_back(work.size());
  std::vector<FrameGeometry> geometry;
  geometry.reserve(fused);
  for (size_t f = 0; f < fused; ++f) {
    geometry.push_back(GeometryOf(*frames[f], options_));
  }
  std::vector<int64_t> updated(work.size(), 0);
  const double voxel_size = options_.voxel_size;
  ParallelFor(0, static_cast<int64_t>(group_begin.size()) - 1,
              options_.num_threads, [&](int64_t g) {
                if (InterruptSignal() != 0) return;  // reported after the loop
                for (size_t e = group_begin[g]; e < group_begin[g + 1]; ++e) {
                  TsdfBlock& block = *blocks_[work[e].first];
                  const FrameGeometry& frame = geometry[work[e].second];
                  updated[e] = internal::UpdateBlock(
                      frame.update,
                      BlockIn(frame.rotation, frame.translation, block.index,
                              voxel_size),
                      BlockIn(frame.color_rotation, frame.color_translation,
                              block.index, voxel_size),
                      block.voxels.data());
                }
              });
  const bool removing = !frames.empty() && frames[0]->deintegrate;
  BUNDLE_RETURN_IF_ERROR(CheckInterrupt(removing ? "during TSDF de-integration"
                                                 : "during TSDF integration"));
  for (size_t f = 0; f < fused; ++f) {
    num_integrated_frames_ += frames[f]->deintegrate ? -1 : 1;
  }
  if (num_fused != nullptr) *num_fused = fused;
  if (summaries != nullptr) {
    summaries->assign(fused, TsdfIntegrationSummary());
    for (size_t e = 0; e < work.size(); ++e) {
      (*summaries)[work[e].second].num_updated_voxels += updated[e];
    }
    // The blocks ran all frames at once: each frame gets its preparation
    // time plus an equal share of that.
    const double shared = timer.ElapsedSeconds() / std::max<size_t>(fused, 1);
    for (size_t f = 0; f < fused; ++f) {
      TsdfIntegrationSummary& s = (*summaries)[f];
      s.num_band_blocks = static_cast<int64_t>(frames[f]->band.size());
      s.num_allocated_blocks = num_allocated[f];
      s.seconds = frames[f]->seconds + shared;
    }
  }
  return status;
}

Status TsdfVolume::Update(const cv::Mat& depth, const cv::Mat& color,
                          const CameraIntrinsics& camera,
                          const Pose3d& world_from_cam,
                          const Pose3d* world_from_color_cam, bool deintegrate,
                          TsdfIntegrationSummary* summary) {
  BUNDLE_RETURN_IF_ERROR(Prepare(depth, color, camera, world_from_cam,
                                 world_from_color_cam, deintegrate,
                                 &scratch_frame_));
  std::vector<TsdfIntegrationSummary> summaries;
  const Status status = IntegrateFrames(
      {&scratch_frame_}, summary != nullptr ? &summaries : nullptr);
  if (status.ok() && summary != nullptr) *summary = summaries[0];
  return status;
}

int64_t TsdfVolume::FreeEmptyBlocks() {
  std::vector<std::unique_ptr<TsdfBlock>> kept;
  kept.reserve(blocks_.size());
  for (auto& block : blocks_) {
    const bool empty = std::all_of(
        block->voxels.begin(), block->voxels.end(),
        [](const TsdfVoxel& voxel) { return voxel.weight <= 0.0f; });
    if (!empty) kept.push_back(std::move(block));
  }
  const int64_t freed = static_cast<int64_t>(blocks_.size() - kept.size());
  blocks_ = std::move(kept);
  block_map_.clear();
  for (size_t i = 0; i < blocks_.size(); ++i) {
    block_map_.emplace(blocks_[i]->index, static_cast<int64_t>(i));
  }
  return freed;
}

void TsdfVolume::Clear() {
  blocks_.clear();
  block_map_.clear();
  num_integrated_frames_ = 0;
}

TsdfStats TsdfVolume::Stats() const {
  TsdfStats stats;
  stats.num_blocks = num_blocks();
  stats.num_voxels = stats.num_blocks * kTsdfVoxelsPerBlock;
  for (const auto& block : blocks_) {
    for (const TsdfVoxel& voxel : block->voxels) {
      if (voxel.weight > 0.0f) ++stats.num_observed_voxels;
    }
  }
  // Hash map node: key, value, next pointer, cached hash.
  const int64_t node_bytes =
      sizeof(std::pair<const Vector3i, int64_t>) + 2 * sizeof(void*);
  stats.bytes = stats.num_blocks * static_cast<int64_t>(sizeof(TsdfBlock)) +
                static_cast<int64_t>(blocks_.capacity() *
                                     sizeof(std::unique_ptr<TsdfBlock>)) +
                static_cast<int64_t>(block_map_.size()) * node_bytes +
                static_cast<int64_t>(block_map_.bucket_count() * sizeof(void*));
  stats.num_integrated_frames = num_integrated_frames_;
  return stats;
}

}  // namespace bundle
