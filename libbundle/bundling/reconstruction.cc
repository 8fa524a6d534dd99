#include "libbundle/bundling/reconstruction.h"

#include <algorithm>
#include <optional>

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
  const int batch = std::max(1, 2 * threads);
  for (size_t begin = 0; begin < todo.size(); begin += batch) {
    const size_t end = std::min(todo.size(), begin + batch);
    std::vector<std::optional<FrameImages>> images(end - begin);
    std::vector<std::string> errors(end - begin);
    ParallelFor(0, static_cast<int64_t>(end - begin), threads, [&](int64_t k) {
      const int index = frames[todo[begin + k]].index;
      StatusOr<RgbdFrame> rgbd = reader.ReadFrame(index);
      if (!rgbd.ok()) {
        errors[k] = rgbd.status().message();
        return;
      }
      StatusOr<FrameImages> pre = PreprocessFrame(
          rgbd->color, rgbd->depth, reader.info().camera, options);
      if (!pre.ok()) {
        errors[k] =
            "frame " + std::to_string(index) + ": " + pre.status().message();
        return;
      }
      images[k] = std::move(*pre);
    });
    for (size_t k = 0; k < images.size(); ++k) {
      if (!images[k]) {
        summary->failures.push_back(errors[k]);
        continue;
      }
      const FrameImages& im = *images[k];
      const int i = todo[begin + k];
      const Pose3d& world_from_cam = frames[i].world_from_cam;
      // The sdf from the depth at its own pose, the colour from the colour
      // image at the colour pose (each voxel projected into both cameras).
      const Status integrated =
          !world_from_depth_cam[i]
              ? volume->Integrate(im.depth, im.color, im.camera, world_from_cam)
              : volume->Integrate(im.depth, im.color, im.camera,
                                  *world_from_depth_cam[i], world_from_cam);
      if (!integrated.ok()) {
        // A signal's message already says where; anything else (the memory
        // budget) stops the stage and names it.
        if (integrated.code() == StatusCode::kCancelled) return integrated;
        return Status(integrated.code(), "fusion of frame " +
                                             std::to_string(frames[i].index) +
                                             ": " + integrated.message());
      }
      if (world_from_depth_cam[i]) ++summary->num_depth_time_compensated;
      ++summary->num_integrated;
    }
    progress.Advance(static_cast<int64_t>(end - begin));
  }
  progress.Finish();
  summary->stats = volume->Stats();
  summary->seconds = timer.ElapsedSeconds();
  return Status::Ok();
}

}  // namespace bundle
