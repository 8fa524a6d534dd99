#include "libbundle/bundling/reconstruction.h"

#include <algorithm>
#include <optional>

#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/timer.h"

namespace bundle {

Status FuseFrames(const SequenceReader& reader,
                  const std::vector<FrameResult>& frames,
                  const FrameOptions& frame_options, int num_threads,
                  bool show_progress, TsdfVolume* volume,
                  FusionSummary* summary) {
  Timer timer;
  const int threads = ResolveNumThreads(num_threads);
  std::vector<int> todo;
  for (const FrameResult& f : frames) {
    if (f.valid) {
      todo.push_back(f.index);
    } else {
      ++summary->num_skipped_invalid;
    }
  }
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
      const int index = todo[begin + k];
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
      BUNDLE_RETURN_IF_ERROR(
          volume->Integrate(im.depth, im.color, im.camera,
                            frames[todo[begin + k]].world_from_cam));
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
