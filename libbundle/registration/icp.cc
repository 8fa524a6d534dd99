#include "libbundle/registration/icp.h"

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <glog/logging.h>

#include "libbundle/registration/association.h"
#include "libbundle/registration/internal/level_aligner.h"
#include "libbundle/registration/sampling.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

using internal::LevelAligner;
using internal::LevelInput;

// The time and the one-line message of a finished summary.
void Finish(const Timer& timer, IcpSummary* summary) {
  summary->seconds = timer.ElapsedSeconds();
  std::ostringstream out;
  out << IcpTerminationName(summary->termination) << " after "
      << summary->total_iterations << " iterations";
  if (summary->usable()) {
    out << "; final RMS " << summary->final_rms * 1000.0 << " mm over "
        << summary->num_inliers << " inliers";
  }
  if (!summary->message.empty()) out << "; " << summary->message;
  summary->message = out.str();
}

// A failed alignment's summary.
IcpSummary Failed(IcpTermination termination, const std::string& why,
                  const Timer& timer, IcpSummary* summary) {
  summary->termination = termination;
  summary->message = why;
  Finish(timer, summary);
  return *summary;
}

Status CheckFrames(const IcpFrame& source, const IcpFrame& target,
                   const IcpOptions& options) {
  std::string error;
  if (!options.Validate(&error)) return InvalidArgument("icp." + error);
  const int num_levels = options.num_levels;
  if (static_cast<int>(source.levels.size()) != num_levels ||
      static_cast<int>(target.levels.size()) != num_levels) {
    return InvalidArgument(
        "frames have " + std::to_string(source.levels.size()) + " and " +
        std::to_string(target.levels.size()) +
        " levels; icp.num_levels = " + std::to_string(num_levels));
  }
  if (options.color_weight > 0 &&
      (!source.has_intensity() || !target.has_intensity())) {
    return InvalidArgument("icp.color_weight > 0 needs colour in both frames");
  }
  return Status::Ok();
}

// The target of level l: its image (projective) or its valid points
// (nearest neighbour; target null when it has none).
struct LevelTarget {
  std::unique_ptr<IcpPointCloud> cloud;
  std::unique_ptr<IcpTarget> target;
};

LevelTarget MakeLevelTarget(const IcpLevel& level, int l,
                            const IcpOptions& options) {
  LevelTarget out;
  if (options.association == IcpAssociation::kProjective) {
    out.target =
        std::make_unique<ProjectiveTarget>(level, options.border_pixels >> l);
  } else {
    out.cloud = std::make_unique<IcpPointCloud>(PointCloudOf(level));
    if (!out.cloud->points.empty()) {
      out.target = std::make_unique<NearestNeighborTarget>(*out.cloud);
    }
  }
  return out;
}

}  // namespace

StatusOr<IcpSummary> AlignFrames(const IcpFrame& source, const IcpFrame& target,
                                 const IcpOptions& options,
                                 Pose3d* target_from_source) {
  CHECK(target_from_source != nullptr);
  const Status input = CheckFrames(source, target, options);
  if (!input.ok()) return input;
  Timer timer;
  LevelAligner aligner(options);
  IcpSummary summary;
  Pose3d T = *target_from_source;
  const bool want_intensity =
      options.color_weight > 0 || options.max_color_difference < 1.0;
  bool level0_converged = false;
  for (int l = options.num_levels - 1; l >= 0; --l) {
    IcpLevelSummary level;
    level.level = l;
    level.width = source.levels[l].camera.width;
    level.height = source.levels[l].camera.height;
    const std::vector<IcpSample> samples =
        SampleLevel(source.levels[l], options, want_intensity);
    const LevelTarget tgt = MakeLevelTarget(target.levels[l], l, options);
    if (samples.empty() || tgt.target == nullptr) {
      summary.levels.push_back(level);
      return Failed(IcpTermination::kNoSamples,
                    "level " + std::to_string(l) + ": no valid " +
                        (samples.empty() ? "source" : "target") + " point",
                    timer, &summary);
    }
    const LevelInput in{&samples, tgt.target.get(),
                        options.iterations_per_level[l]};
    std::string failure;
    const bool ok = aligner.RunLevel(in, &T, &level, &failure);
    summary.total_iterations += level.iterations;
    summary.levels.push_back(level);
    if (!ok) {
      return Failed(IcpTermination::kTooFewInliers, failure, timer, &summary);
    }
    if (l > 0) continue;
    level0_converged = level.converged;
    aligner.Evaluate(in, T, &summary.num_inliers, &summary.final_rms);
    if (summary.num_inliers < options.min_inliers) {
      return Failed(
          IcpTermination::kTooFewInliers,
          "final association: " + std::to_string(summary.num_inliers) +
              " inlier pairs < icp.min_inliers = " +
              std::to_string(options.min_inliers),
          timer, &summary);
    }
  }
  summary.termination = level0_converged ? IcpTermination::kConverged
                                         : IcpTermination::kMaxIterations;
  *target_from_source = T;
  Finish(timer, &summary);
  return summary;
}

StatusOr<IcpSummary> AlignPointClouds(const IcpPointCloud& source,
                                      const IcpPointCloud& target,
                                      const IcpOptions& options,
                                      Pose3d* target_from_source) {
  CHECK(target_from_source != nullptr);
  IcpOptions one = options;
  one.num_levels = 1;
  one.iterations_per_level = {options.iterations_per_level.empty()
                                  ? 0
                                  : options.iterations_per_level[0]};
  one.association = IcpAssociation::kNearestNeighbor;
  one.color_weight = 0;
  std::string error;
  if (!one.Validate(&error)) return InvalidArgument("icp." + error);
  if (source.points.empty() || target.points.empty()) {
    return InvalidArgument("point clouds must not be empty");
  }
  if (source.normals.size() != source.points.size() ||
      target.normals.size() != target.points.size()) {
    return InvalidArgument("every point needs a normal");
  }
  Timer timer;
  LevelAligner aligner(one);
  IcpSummary summary;
  IcpLevelSummary level;
  const std::vector<IcpSample> samples = SampleCloud(source, one);
  if (samples.empty()) {
    return Failed(IcpTermination::kNoSamples, "no valid source point", timer,
                  &summary);
  }
  const NearestNeighborTarget tgt(target);
  const LevelInput in{&samples, &tgt, one.iterations_per_level[0]};
  Pose3d T = *target_from_source;
  std::string failure;
  const bool ok = aligner.RunLevel(in, &T, &level, &failure);
  summary.total_iterations = level.iterations;
  summary.levels.push_back(level);
  if (!ok) {
    return Failed(IcpTermination::kTooFewInliers, failure, timer, &summary);
  }
  aligner.Evaluate(in, T, &summary.num_inliers, &summary.final_rms);
  summary.termination = level.converged ? IcpTermination::kConverged
                                        : IcpTermination::kMaxIterations;
  *target_from_source = T;
  Finish(timer, &summary);
  return summary;
}

}  // namespace bundle
