#include "libbundle/controllers/reconstruction_controller.h"

#include <algorithm>
#include <new>
#include <sstream>
#include <utility>

#include "libbundle/controllers/report_json.h"
#include "libbundle/util/interrupt.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

// DataError naming the first frames and why they got no pose.
Status NoPoseError(const std::vector<FrameResult>& frames) {
  std::string why;
  for (size_t k = 0; k < frames.size() && k < 3; ++k) {
    why +=
        "; frame " + std::to_string(frames[k].index) + ": " + frames[k].reason;
  }
  if (frames.size() > 3) why += "; ...";
  return DataError("no frame got a pose (" + std::to_string(frames.size()) +
                   " frames)" + why + "; nothing was written");
}

// The estimate (one pose per frame, identity where invalid) and the ground
// truth of the frames that have one.
void SetTrajectories(const SequenceReader& reader,
                     ReconstructionResult* result) {
  for (const FrameResult& f : result->bundling.frames) {
    StampedPose p;
    p.timestamp = f.timestamp;
    p.valid = f.valid;
    p.world_from_cam = f.valid ? f.world_from_cam : Pose3d::Identity();
    result->estimate.push_back(p);
    const FrameInfo& info = reader.Frame(f.index);
    if (info.world_from_cam_gt) {
      result->ground_truth.push_back(
          {info.timestamp, *info.world_from_cam_gt, true});
    }
  }
}

Json EvaluationJson(const ReconstructionEvaluation& e) {
  Json j = Json::object();
  if (e.ate) j["ate"] = ErrorStatsJson(e.ate->translation);
  if (e.rpe) {
    j["rpe_per_frame"] = {{"translation_m", ErrorStatsJson(e.rpe->translation)},
                          {"rotation_deg", ErrorStatsJson(e.rpe->rotation)}};
  }
  if (e.mesh) {
    j["mesh_accuracy_m"] = ErrorStatsJson(e.mesh->accuracy);
    j["mesh_completeness"] = e.mesh->completeness;
    j["mesh_f_score"] = e.mesh->f_score;
  }
  return j;
}

Json TimesJson(const ReconstructionResult& r) {
  const BundlingTimes& t = r.bundling.times;
  Json j;
  j["features_s"] = t.features_s;
  j["local_matching_s"] = t.local_matching_s;
  j["local_chain_solve_verify_s"] = t.local_chain_solve_verify_s;
  j["global_matching_s"] = t.global_matching_s;
  j["global_solve_s"] = t.global_solve_s;
  j["refine_s"] = t.refine_s;
  j["bundling_s"] = t.total_s;
  j["tsdf_s"] = r.tsdf_s;
  j["mesh_s"] = r.mesh_s;
  j["total_s"] = r.total_s;
  return j;
}

Json FusionJson(const ReconstructionResult& r) {
  Json j = Json::object();
  if (!r.fused) return j;
  const FusionSummary& f = r.fusion;
  j["integrated_frames"] = f.num_integrated;
  j["skipped_invalid"] = f.num_skipped_invalid;
  j["depth_time_compensated"] = f.num_depth_time_compensated;
  j["failures"] = f.failures;
  j["blocks"] = f.stats.num_blocks;
  j["bytes"] = f.stats.bytes;
  j["vertices"] = r.mesh.vertices.size();
  j["faces"] = r.mesh.faces.size();
  return j;
}

}  // namespace

bool ReconstructionOptions::Validate(std::string* error) const {
  return bundling.Validate(error) && tsdf.Validate(error) &&
         mesh.Validate(error);
}

Json ReconstructionResult::ToJson() const {
  const BundlingResult& b = bundling;
  Json report;
  report["sequence"] = sequence_name;
  report["format"] = format;
  report["camera"] = camera;
  report["frames"] = static_cast<int>(b.frames.size());
  report["invalid_frames"] = b.num_invalid_frames;
  report["depth_timing"] = DepthTimingJson(b.depth_timing);
  report["evaluation"] = EvaluationJson(evaluation);
  report["times"] = TimesJson(*this);
  report["fps"] = b.frames.size() / std::max(1e-9, total_s);
  Json chunks = Json::array();
  CorrespondenceStats local_total;
  for (const ChunkSummary& c : b.chunks) {
    chunks.push_back(ChunkSummaryJson(c));
    local_total.Add(c.correspondences);
  }
  report["local"] = {{"chunks", static_cast<int>(b.chunks.size())},
                     {"correspondences", CorrespondenceStatsJson(local_total)}};
  report["global"] = LevelSummaryJson(b.global);
  report["refine"] = LevelSummaryJson(b.refine);
  report["chunks"] = chunks;
  Json invalid = Json::array();
  for (const FrameResult& f : b.frames) {
    if (!f.valid) invalid.push_back({{"frame", f.index}, {"reason", f.reason}});
  }
  report["invalid"] = invalid;
  report["fusion"] = FusionJson(*this);
  // Every key of the run's effective config (`bundlekit config --dump`).
  report["config"] = config_yaml;
  return report;
}

ReconstructionController::ReconstructionController(
    const ReconstructionOptions& options)
    : options_(options) {}

StatusOr<ReconstructionResult> ReconstructionController::Run(
    const SequenceReader& reader, ReconstructionInput input,
    ReconstructionObserver* observer) const {
  Timer total;
  std::string error;
  if (!options_.Validate(&error)) return InvalidArgument(error);
  ReconstructionObserver none;
  if (observer == nullptr) observer = &none;
  ReconstructionResult result;
  result.sequence_name = std::move(input.sequence_name);
  result.config_yaml = std::move(input.config_yaml);
  result.format = reader.info().format;
  result.camera = reader.info().camera.name;
  StatusOr<BundlingResult> bundled =
      Bundle(reader, std::move(input.chunks), observer);
  if (!bundled.ok()) return bundled.status();
  result.bundling = std::move(*bundled);
  if (result.bundling.num_invalid_frames ==
      static_cast<int>(result.bundling.frames.size())) {
    return NoPoseError(result.bundling.frames);
  }
  SetTrajectories(reader, &result);
  BUNDLE_RETURN_IF_ERROR(observer->OnBundled(result));
  if (options_.fuse) {
    BUNDLE_RETURN_IF_ERROR(FuseAndMesh(reader, observer, &result));
  }
  Evaluate(input.gt_mesh, &result);
  result.total_s = total.ElapsedSeconds();
  return result;
}

StatusOr<std::vector<ChunkResult>> ReconstructionController::RunChunks(
    const SequenceReader& reader, int first_chunk, int end_chunk) const {
  const BundlingRunOptions run = RunOptions();
  StatusOr<int> num_frames = NumBundlingFrames(reader, run);
  if (!num_frames.ok()) return num_frames.status();
  return RunChunkStages(reader, options_.bundling, *num_frames, first_chunk,
                        end_chunk, run);
}

BundlingRunOptions ReconstructionController::RunOptions() const {
  BundlingRunOptions run;
  run.max_frames = options_.max_frames;
  run.show_progress = options_.show_progress;
  return run;
}

StatusOr<BundlingResult> ReconstructionController::Bundle(
    const SequenceReader& reader,
    std::optional<std::vector<ChunkResult>> chunks,
    ReconstructionObserver* observer) const {
  const BundlingRunOptions run = RunOptions();
  observer->BeforeStage(ReconstructionStage::kBundling);
  StatusOr<BundlingResult> bundled = [&]() -> StatusOr<BundlingResult> {
    if (!chunks) return RunBundling(reader, options_.bundling, run);
    StatusOr<int> num_frames = NumBundlingFrames(reader, run);
    if (!num_frames.ok()) return num_frames.status();
    return BundleChunks(reader, options_.bundling, *num_frames,
                        std::move(*chunks));
  }();
  BUNDLE_RETURN_IF_ERROR(
      observer->AfterStage(ReconstructionStage::kBundling, bundled.status()));
  return bundled;
}

Status ReconstructionController::FuseAndMesh(
    const SequenceReader& reader, ReconstructionObserver* observer,
    ReconstructionResult* result) const {
  TsdfVolume volume(options_.tsdf);
  observer->BeforeStage(ReconstructionStage::kFusion);
  Status fusion_status;
  StatusOr<TriangleMesh> extracted = TriangleMesh();
  Timer mesh_timer;
  try {
    // Each depth image is placed with the bundler's depth-offset correction.
    FrameOptions frame_options = options_.bundling.front_end.frames;
    frame_options.depth_timing.offset_correction_s =
        result->bundling.depth_timing.applied_correction_s;
    fusion_status = FuseFrames(reader, result->bundling.frames, frame_options,
                               options_.num_threads, options_.show_progress,
                               &volume, &result->fusion);
    mesh_timer.Restart();
    if (fusion_status.ok() && InterruptSignal() == 0) {
      extracted = ExtractMesh(volume, options_.mesh);
    }
  } catch (const std::bad_alloc&) {
    std::ostringstream out;
    out << "fusion: out of memory (std::bad_alloc) with " << volume.num_blocks()
        << " TSDF blocks at tsdf.voxel_size = "
        << FormatDouble(options_.tsdf.voxel_size)
        << " m; use a coarser tsdf.voxel_size or a smaller "
           "tsdf.max_memory_mb";
    fusion_status = InternalError(out.str());
  }
  result->mesh_s = mesh_timer.ElapsedSeconds();
  BUNDLE_RETURN_IF_ERROR(
      observer->AfterStage(ReconstructionStage::kFusion, fusion_status));
  result->tsdf_s = result->fusion.seconds;
  BUNDLE_RETURN_IF_ERROR(
      observer->AfterStage(ReconstructionStage::kMeshing, extracted.status()));
  if (extracted.ok()) result->mesh = std::move(*extracted);
  result->fused = true;
  return observer->OnMeshed(*result, volume);
}

void ReconstructionController::Evaluate(const TriangleMesh* gt_mesh,
                                        ReconstructionResult* result) const {
  if (result->ground_truth.size() < 2) return;
  ReconstructionEvaluation& e = result->evaluation;
  StatusOr<AteResult> ate = ComputeAte(result->ground_truth, result->estimate);
  if (ate.ok()) e.ate = std::move(*ate);
  RpeOptions rpe_options;
  rpe_options.unit = RpeUnit::kFrames;
  StatusOr<RpeResult> rpe =
      ComputeRpe(result->ground_truth, result->estimate, rpe_options);
  if (rpe.ok()) e.rpe = std::move(*rpe);
  if (gt_mesh == nullptr || !e.ate || result->mesh.vertices.empty()) return;
  // The estimate's world is its first frame's camera; the GT mesh is in the
  // scene's: map the mesh with the alignment of the views.
  StatusOr<MeshEvalResult> m =
      EvaluateMesh(AlignMesh(result->mesh, e.ate->gt_from_est_views), *gt_mesh,
                   MeshEvalOptions());
  if (m.ok()) e.mesh = std::move(*m);
}

}  // namespace bundle
