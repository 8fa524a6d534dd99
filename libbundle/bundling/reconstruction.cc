#include "libbundle/bundling/reconstruction.h"

#include <algorithm>
#include <optional>

#include "libbundle/util/interrupt.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/timer.h"

namespace bundle {

std::vector<std::optional<Pose3d>> WorldFromDepthCam(
    const SequenceReader& reader, const std::vector<FrameResult>& frames,
    const DepthTimingOptions& options) {
  const size_t n = frames.size();
  std::vector<FrameTimestamps> timestamps(n);
  std::vector<std::optional<Pose3d>> world_from_cam(n);
  for (size_t i = 0; i < n; ++i) {
    const FrameInfo& info = reader.Frame(frames[i].index);
    timestamps[i] = {info.timestamp, info.depth_timestamp};
    if (frames[i].valid) world_from_cam[i] = frames[i].world_from_cam;
  }
  const std::vector<std::optional<Pose3d>> color_from_depth =
      EstimateColorFromDepth(timestamps, world_from_cam, options);
  std::vector<std::optional<Pose3d>> world_from_depth_cam(n);
  for (size_t i = 0; i < n; ++i) {
    if (color_from_depth[i]) {
      world_from_depth_cam[i] = *world_from_cam[i] * *color_from_depth[i];
    }
  }
  return world_from_depth_cam;
}

namespace {

// Reads and preprocesses `frame` and prepares it for the volume. A frame
// that cannot be read or preprocessed is skipped: *skipped says why, Ok is
// returned. A frame the volume refuses returns the volume's status.
Status PrepareForFusion(const SequenceReader& reader, const FrameResult& frame,
                        const std::optional<Pose3d>& world_from_depth_cam,
                        const FrameOptions& options, const TsdfVolume& volume,
                        TsdfFrame* prepared, std::string* skipped) {
  StatusOr<RgbdFrame> rgbd = reader.ReadFrame(frame.index);
  if (!rgbd.ok()) {
    *skipped = rgbd.status().message();
    return Status::Ok();
  }
  StatusOr<FrameImages> pre =
      PreprocessFrame(rgbd->color, rgbd->depth, reader.info().camera, options);
  if (!pre.ok()) {
    *skipped =
        "frame " + std::to_string(frame.index) + ": " + pre.status().message();
    return Status::Ok();
  }
  // The sdf from the depth at its own pose, the colour from the colour image
  // at the colour pose (each voxel projected into both cameras).
  return volume.Prepare(
      pre->depth, pre->color, pre->camera,
      world_from_depth_cam ? *world_from_depth_cam : frame.world_from_cam,
      world_from_depth_cam ? &frame.world_from_cam : nullptr,
      /*deintegrate=*/false, prepared);
}

}  // namespace

Status FuseFrames(const SequenceReader& reader,
                  const std::vector<FrameResult>& frames,
                  const FrameOptions& frame_options, int num_threads,
                  bool show_progress, TsdfVolume* volume,
                  FusionSummary* summary) {
  Timer timer;
  const int threads = ResolveNumThreads(num_threads);
  // Positions in `frames` of the valid frames.
  std::vector<int> todo;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].valid) {
      todo.push_back(static_cast<int>(i));
    } else {
      ++summary->num_skipped_invalid;
    }
  }
  const std::vector<std::optional<Pose3d>> world_from_depth_cam =
      WorldFromDepthCam(reader, frames, frame_options.depth_timing);
  FrameOptions options = frame_options;
  options.num_threads = 1;
  options.pyramid_levels = 1;  // fusion reads only the full-resolution images
  Progress progress("integrate", static_cast<int64_t>(todo.size()),
                    show_progress);
  // Batches of frames: read, preprocess and prepared for the volume in
  // parallel, then fused together (the volume's threads run over blocks), so
  // both phases keep every thread busy.
  const int batch = std::max(4, 4 * threads);
  std::vector<TsdfFrame> prepared(batch);
  for (size_t begin = 0; begin < todo.size(); begin += batch) {
    const size_t end = std::min(todo.size(), begin + batch);
    // Per slot: why the frame could not be read (it is skipped), or why
    // the volume refused it (that stops the stage).
    std::vector<std::string> errors(end - begin);
    std::vector<Status> refused(end - begin);
    ParallelFor(0, static_cast<int64_t>(end - begin), threads, [&](int64_t k) {
      const int i = todo[begin + k];
      refused[k] = PrepareForFusion(reader, frames[i], world_from_depth_cam[i],
                                    options, *volume, &prepared[k], &errors[k]);
    });
    BUNDLE_RETURN_IF_ERROR(CheckInterrupt("during TSDF integration"));
    std::vector<const TsdfFrame*> ready;
    std::vector<int> ready_frames;  // positions in `frames`
    for (size_t k = 0; k < end - begin; ++k) {
      const int index = frames[todo[begin + k]].index;
      if (!refused[k].ok()) {
        return Status(refused[k].code(), "fusion of frame " +
                                             std::to_string(index) + ": " +
                                             refused[k].message());
      }
      if (!errors[k].empty()) {
        summary->failures.push_back(errors[k]);
        continue;
      }
      ready.push_back(&prepared[k]);
      ready_frames.push_back(todo[begin + k]);
    }
    size_t fused = 0;
    const Status integrated = volume->IntegrateFrames(ready, nullptr, &fused);
    for (size_t k = 0; k < fused; ++k) {
      if (world_from_depth_cam[ready_frames[k]]) {
        ++summary->num_depth_time_compensated;
      }
      ++summary->num_integrated;
    }
    if (!integrated.ok()) {
      // A signal's message already says where; anything else (the memory
      // budget) stops the stage and names it.
      if (integrated.code() == StatusCode::kCancelled) return integrated;
      return Status(integrated.code(),
                    "fusion of frame " +
                        std::to_string(frames[ready_frames[fused]].index) +
                        ": " + integrated.message());
    }
    progress.Advance(static_cast<int64_t>(end - begin));
  }
  progress.Finish();
  summary->stats = volume->Stats();
  summary->seconds = timer.ElapsedSeconds();
  return Status::Ok();
}

}  // namespace bundle
