// bundlekit reconstruct: the whole offline pipeline (DESIGN.md job 1) —
// hierarchical bundling (libbundle/bundling), TSDF fusion and marching cubes
// (libbundle/tsdf) — writing trajectory.txt, mesh.ply, report.json, report.html
// and, with --save-problem, global_problem.bin (BundleProblem::Write).
// Sharded: --chunks A:B runs the frame and chunk stages of chunks [A, B) into
// a shard folder; --from-shards runs the rest from the shards of every chunk
// (apps/shards.h); `bundlekit plan` prints the ranges.
#include <cstdio>
#include <iostream>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/interruptible_reader.h"
#include "apps/pipeline_config.h"
#include "apps/reconstruct_report.h"
#include "apps/sequence_options.h"
#include "apps/shards.h"
#include "apps/solver_config.h"
#include "apps/third_party_log.h"
#include "apps/tracking_config.h"
#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/reconstruction.h"
#include "libbundle/eval/mesh_eval.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/io/camera_presets.h"
#include "libbundle/io/config.h"
#include "libbundle/io/ply.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/interrupt.h"
#include "libbundle/util/string_util.h"
#include "libbundle/util/timer.h"

namespace bundle {
namespace {

using Json = nlohmann::ordered_json;

struct ReconstructArgs {
  std::string sequence;
  std::string out;
  std::string config;
  std::vector<std::string> sets;
  // --format, --camera, --depth-scale, --groundtruth, --associations,
  // --association (apps/sequence_options.h).
  SequenceOptions sequence_options;
  int frames = 0;
  bool save_problem = false;
  int threads = 0;
  bool quiet = false;
  bool strict = false;  // a bad frame fails the run (default: skip it)
  std::string chunks;   // --chunks A:B
  std::vector<std::string> from_shards;  // --from-shards SHARD...
};

Json StatsJson(const CorrespondenceStats& c) {
  Json j;
  j["pairs"] = c.num_pairs;
  j["accepted_pairs"] = c.num_accepted;
  j["removed_by_residual"] = c.num_removed_by_residual;
  j["correspondences"] = {{"raw", c.counts.raw},
                          {"kabsch", c.counts.kabsch},
                          {"degenerate", c.counts.degenerate},
                          {"surface_area", c.counts.surface_area},
                          {"dense_verify", c.counts.dense_verify}};
  Json rejected = Json::object();
  for (const auto& [stage, n] : c.rejected_at) rejected[stage] = n;
  j["rejected_pairs_at"] = rejected;
  return j;
}

Json ErrorStatsJson(const ErrorStats& e) {
  return {{"count", e.count},   {"rmse", e.rmse}, {"mean", e.mean},
          {"median", e.median}, {"std", e.std},   {"min", e.min},
          {"max", e.max}};
}

// Options from LoadCommandConfig (default.yaml, --config, --set), checked
// before any work; *config_yaml is the effective config (every key).
Status LoadOptions(const ReconstructArgs& args, PipelineOptions* options,
                   std::string* config_yaml) {
  StatusOr<CommandConfig> config = LoadCommandConfig(args.config, args.sets);
  if (!config.ok()) return config.status();
  *options = config->pipeline;
  *config_yaml = config->effective_yaml;
  options->bundling.num_threads = args.threads;
  options->tsdf.num_threads = args.threads;
  options->mesh.num_threads = args.threads;
  options->synth.num_threads = args.threads;
  if (!args.sequence_options.camera.empty() && args.sequence.empty()) {
    StatusOr<CameraIntrinsics> camera =
        LoadCamera(args.sequence_options.camera);
    if (!camera.ok()) {
      return InvalidArgument("--camera: " + camera.status().message());
    }
    options->synth.camera = *camera;
  }
  if (args.frames > 0 && args.sequence.empty()) {
    options->synth.num_frames = args.frames;
  }
  return ValidateOptions(*options);
}

// The sequence of the run: the one named, or the built-in synthetic scene
// (*synthetic then points to it).
StatusOr<std::unique_ptr<SequenceReader>> OpenRunSequence(
    const ReconstructArgs& args, const PipelineOptions& options,
    const SyntheticSequence** synthetic) {
  if (args.sequence.empty()) {
    StatusOr<std::unique_ptr<SyntheticSequence>> s =
        SyntheticSequence::Create(options.synth);
    if (!s.ok()) return s.status();
    *synthetic = s->get();
    return std::unique_ptr<SequenceReader>(std::move(*s));
  }
  return OpenSequence(args.sequence, args.sequence_options);
}

// report.json's depth_timing block (bundling/depth_offset.h), milliseconds.
Json DepthTimingJson(const DepthOffsetEstimate& e) {
  Json j;
  j["stamped_offset_ms"] = 1e3 * e.stamped_offset_s;
  j["configured_correction_ms"] = 1e3 * e.configured_correction_s;
  j["estimated"] = e.estimated;
  if (e.estimated) {
    j["estimated_correction_ms"] = 1e3 * e.estimated_correction_s;
    j["standard_error_ms"] = 1e3 * e.standard_error_s;
    j["cost_drop"] = e.cost_drop;
  }
  j["applied"] = e.applied;
  j["applied_correction_ms"] = 1e3 * e.applied_correction_s;
  j["pilot_chunks"] = e.num_pilot_chunks;
  j["pilot_s"] = e.seconds;
  j["reason"] = e.reason;
  return j;
}

// --strict: the first frame the reader failed to read fails the run.
Status CheckStrict(const ReconstructArgs& args,
                   const InterruptibleReader& frames,
                   const std::string& not_written) {
  if (!args.strict || frames.FirstFailure().ok()) return Status::Ok();
  return Status(frames.FirstFailure().code(),
                frames.FirstFailure().message() +
                    " (--strict stops at the first bad frame; " + not_written +
                    ")");
}

// --chunks A:B: the frame and chunk stages of those chunks into the shard
// folder args.out.
Status RunShard(const ReconstructArgs& args, const InterruptibleReader& frames,
                const BundlingOptions& bundling, int num_frames,
                const std::string& fingerprint, const BundlingRunOptions& run) {
  const int num_chunks =
      static_cast<int>(PlanChunks(num_frames, bundling).size());
  StatusOr<std::pair<int, int>> range =
      ParseChunkRange(args.chunks, num_chunks);
  if (!range.ok()) return range.status();
  StatusOr<std::vector<ChunkResult>> chunks = RunChunkStages(
      frames, bundling, num_frames, range->first, range->second, run);
  BUNDLE_RETURN_IF_ERROR(
      CheckInterrupt("during the chunk stages; the shard "
                     "was not written"));
  if (!chunks.ok()) return chunks.status();
  BUNDLE_RETURN_IF_ERROR(
      CheckStrict(args, frames, "the shard was not written"));
  ChunkShard shard;
  shard.fingerprint = fingerprint;
  shard.total_chunks = num_chunks;
  shard.first_chunk = range->first;
  shard.chunks = std::move(*chunks);
  BUNDLE_RETURN_IF_ERROR(WriteShardFolder(
      args.out, args.sequence.empty() ? "synthetic" : args.sequence, shard));
  if (!args.quiet) {
    std::cout << "shard: chunks " << range->first << ":" << range->second
              << " of " << num_chunks << " in "
              << JoinPath(args.out, "chunks.bin") << "\n";
  }
  return Status::Ok();
}

Status RunReconstruct(const ReconstructArgs& args) {
  Timer total;
  PipelineOptions options;
  std::string config_yaml;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options, &config_yaml));
  if (!args.chunks.empty() && !args.from_shards.empty()) {
    return InvalidArgument(
        "--chunks and --from-shards exclude each other (a shard run writes "
        "chunk results; a run from shards reads them)");
  }
  const SyntheticSequence* synthetic = nullptr;
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenRunSequence(args, options, &synthetic);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<SequenceReader> reader = std::move(*opened);
  BundlingRunOptions run;
  run.max_frames = args.frames;
  run.show_progress = !args.quiet;
  StatusOr<int> num_frames = NumBundlingFrames(*reader, run);
  if (!num_frames.ok()) return num_frames.status();
  const std::string fingerprint =
      ShardFingerprint(*reader, *num_frames, config_yaml);
  // Shards are read and checked before anything is written.
  std::optional<std::vector<ChunkResult>> shard_chunks;
  if (!args.from_shards.empty()) {
    StatusOr<std::vector<ChunkResult>> read = ReadShards(
        args.from_shards, fingerprint,
        static_cast<int>(PlanChunks(*num_frames, options.bundling).size()));
    if (!read.ok()) return read.status();
    shard_chunks = std::move(*read);
  }
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
  // SIGINT/SIGTERM stop the run at the next frame or stage (interrupt.h);
  // outputs already written stay complete, the others untouched.
  InstallInterruptHandlers();
  InterruptibleReader frames(reader.get());
  if (!args.chunks.empty()) {
    return RunShard(args, frames, options.bundling, *num_frames, fingerprint,
                    run);
  }
  StatusOr<BundlingResult> bundled =
      shard_chunks ? BundleChunks(frames, options.bundling, *num_frames,
                                  std::move(*shard_chunks))
                   : RunBundling(frames, options.bundling, run);
  BUNDLE_RETURN_IF_ERROR(CheckStageInterrupt(
      "bundling", frames,
      "nothing was written; files already in " + args.out + " are unchanged"));
  if (!bundled.ok()) return bundled.status();
  BUNDLE_RETURN_IF_ERROR(CheckStrict(args, frames, "nothing was written"));
  const BundlingResult& result = *bundled;
  if (!args.quiet) {
    const DepthOffsetEstimate& e = result.depth_timing;
    std::cout << "depth timing: stamped offset "
              << FormatDouble(1e3 * e.stamped_offset_s, 3) << " ms, correction "
              << FormatDouble(1e3 * e.applied_correction_s, 3) << " ms ("
              << e.reason << ")\n";
  }
  if (result.num_invalid_frames == static_cast<int>(result.frames.size())) {
    // A run without a single pose has failed: say why, write nothing.
    std::string why;
    for (size_t k = 0; k < result.frames.size() && k < 3; ++k) {
      why += "; frame " + std::to_string(result.frames[k].index) + ": " +
             result.frames[k].reason;
    }
    if (result.frames.size() > 3) why += "; ...";
    return DataError("no frame got a pose (" +
                     std::to_string(result.frames.size()) + " frames)" + why +
                     "; nothing was written");
  }

  Trajectory estimate;
  Trajectory ground_truth;
  for (const FrameResult& f : result.frames) {
    StampedPose p;
    p.timestamp = f.timestamp;
    p.valid = f.valid;
    p.world_from_cam = f.valid ? f.world_from_cam : Pose3d::Identity();
    estimate.push_back(p);
    const FrameInfo& info = reader->Frame(f.index);
    if (info.world_from_cam_gt) {
      ground_truth.push_back({info.timestamp, *info.world_from_cam_gt, true});
    }
    if (!f.valid && !args.quiet) {
      std::cerr << "bundlekit reconstruct: "
                << InvalidFrameLine(f.index, f.reason) << "\n";
    }
  }
  // trajectory.txt is written before fusion so that an interrupt there keeps
  // it; a run that fails later (fusion past the TSDF memory budget) must not
  // leave it behind: run_failed puts back what the folder held before.
  const std::string trajectory_path = JoinPath(args.out, "trajectory.txt");
  const StatusOr<std::string> earlier_trajectory =
      ReadFileToString(trajectory_path);
  const auto run_failed = [&](const Status& failure) -> Status {
    if (failure.code() == StatusCode::kCancelled) return failure;
    std::string undo;
    if (earlier_trajectory.ok()) {
      const Status restored =
          WriteFileAtomically(trajectory_path, *earlier_trajectory);
      undo = restored.ok() ? "; trajectory.txt was restored to the earlier "
                             "run's"
                           : "; " + restored.message();
    } else {
      std::remove(trajectory_path.c_str());
      undo = "; nothing was written";
    }
    return Status(failure.code(), failure.message() + undo);
  };
  BUNDLE_RETURN_IF_ERROR(WriteTumTrajectory(trajectory_path, estimate));
  if (args.save_problem) {
    BUNDLE_RETURN_IF_ERROR(
        result.global_problem.Write(JoinPath(args.out, "global_problem.bin")));
  }

  Json report;
  report["sequence"] = args.sequence.empty() ? "synthetic" : args.sequence;
  report["format"] = reader->info().format;
  report["camera"] = reader->info().camera.name;
  report["frames"] = static_cast<int>(result.frames.size());
  report["invalid_frames"] = result.num_invalid_frames;
  report["depth_timing"] = DepthTimingJson(result.depth_timing);

  // --- TSDF and mesh
  Json fusion = Json::object();
  TriangleMesh mesh;
  std::vector<ReportImage> views;  // ray casts for report.html
  double tsdf_s = 0.0, mesh_s = 0.0;
  if (options.write_mesh) {
    TsdfVolume volume(options.tsdf);
    FusionSummary fused;
    frames.Reset();
    Status fusion_status;
    StatusOr<TriangleMesh> extracted = TriangleMesh();
    Timer mesh_timer;
    try {
      // The fusion places each depth image with the bundler's correction.
      FrameOptions frame_options = options.bundling.front_end.frames;
      frame_options.depth_timing.offset_correction_s =
          result.depth_timing.applied_correction_s;
      fusion_status = FuseFrames(frames, result.frames, frame_options,
                                 args.threads, !args.quiet, &volume, &fused);
      mesh_timer.Restart();
      if (fusion_status.ok() && InterruptSignal() == 0) {
        extracted = ExtractMesh(volume, options.mesh);
      }
    } catch (const std::bad_alloc&) {
      std::ostringstream out;
      out << "fusion: out of memory (std::bad_alloc) with "
          << volume.num_blocks() << " TSDF blocks at tsdf.voxel_size = "
          << FormatDouble(options.tsdf.voxel_size)
          << " m; use a coarser tsdf.voxel_size or a smaller "
             "tsdf.max_memory_mb";
      fusion_status = InternalError(out.str());
    }
    if (!fusion_status.ok() && fusion_status.code() != StatusCode::kCancelled) {
      return run_failed(fusion_status);
    }
    BUNDLE_RETURN_IF_ERROR(CheckStageInterrupt(
        "fusion", frames,
        "trajectory.txt is complete; mesh.ply and the reports were not "
        "written"));
    tsdf_s = fused.seconds;
    if (!extracted.ok() &&
        extracted.status().code() != StatusCode::kCancelled) {
      return run_failed(extracted.status());
    }
    BUNDLE_RETURN_IF_ERROR(CheckInterrupt(
        "during meshing; trajectory.txt is complete; mesh.ply and the reports "
        "were not written"));
    mesh = std::move(*extracted);
    BUNDLE_RETURN_IF_ERROR(WritePly(JoinPath(args.out, "mesh.ply"), mesh));
    mesh_s = mesh_timer.ElapsedSeconds();
    views = RenderReconstructionViews(volume, reader->info().camera,
                                      result.frames, 3, args.threads);
    fusion["integrated_frames"] = fused.num_integrated;
    fusion["skipped_invalid"] = fused.num_skipped_invalid;
    fusion["depth_time_compensated"] = fused.num_depth_time_compensated;
    fusion["failures"] = fused.failures;
    fusion["blocks"] = fused.stats.num_blocks;
    fusion["bytes"] = fused.stats.bytes;
    fusion["vertices"] = mesh.vertices.size();
    fusion["faces"] = mesh.faces.size();
  }

  // --- evaluation
  Json eval = Json::object();
  if (ground_truth.size() >= 2 &&
      result.num_invalid_frames < static_cast<int>(result.frames.size())) {
    StatusOr<AteResult> ate = ComputeAte(ground_truth, estimate);
    if (ate.ok()) eval["ate"] = ErrorStatsJson(ate->translation);
    RpeOptions rpe_options;
    rpe_options.unit = RpeUnit::kFrames;
    StatusOr<RpeResult> rpe = ComputeRpe(ground_truth, estimate, rpe_options);
    if (rpe.ok()) {
      eval["rpe_per_frame"] = {
          {"translation_m", ErrorStatsJson(rpe->translation)},
          {"rotation_deg", ErrorStatsJson(rpe->rotation)}};
    }
    if (ate.ok() && !args.quiet) {
      std::cout << "ATE RMSE " << ate->translation.rmse * 100.0 << " cm over "
                << ate->translation.count << " frames\n";
    }
    if (synthetic != nullptr && ate.ok() && !mesh.vertices.empty()) {
      // The estimate's world is its first frame's camera; the GT mesh is in
      // the scene's: map the mesh with the ATE alignment.
      StatusOr<MeshEvalResult> m =
          EvaluateMesh(AlignMesh(mesh, ate->gt_from_est), synthetic->GtMesh(),
                       MeshEvalOptions());
      if (m.ok()) {
        eval["mesh_accuracy_m"] = ErrorStatsJson(m->accuracy);
        eval["mesh_completeness"] = m->completeness;
        eval["mesh_f_score"] = m->f_score;
        if (!args.quiet) {
          std::cout << "mesh accuracy mean " << m->accuracy.mean * 100.0
                    << " cm, completeness " << m->completeness << "\n";
        }
      }
    }
  }
  report["evaluation"] = eval;

  Json times;
  times["features_s"] = result.times.features_s;
  times["local_matching_s"] = result.times.local_matching_s;
  times["local_solve_s"] = result.times.local_solve_s;
  times["global_matching_s"] = result.times.global_matching_s;
  times["global_solve_s"] = result.times.global_solve_s;
  times["refine_s"] = result.times.refine_s;
  times["bundling_s"] = result.times.total_s;
  times["tsdf_s"] = tsdf_s;
  times["mesh_s"] = mesh_s;
  times["total_s"] = total.ElapsedSeconds();
  report["times"] = times;
  report["fps"] = result.frames.size() / std::max(1e-9, total.ElapsedSeconds());

  Json chunks = Json::array();
  CorrespondenceStats local_total;
  for (const ChunkSummary& c : result.chunks) {
    Json j;
    j["index"] = c.index;
    j["frames"] = {c.first_frame, c.last_frame};
    j["keyframe"] = c.keyframe;
    j["valid_frames"] = c.num_valid_frames;
    j["keyframe_features"] = c.num_keyframe_features;
    j["solution"] = c.solution;
    j["icp_fallback_frames"] = c.num_icp_fallback;
    if (!c.message.empty()) j["message"] = c.message;
    j["max_residual_m"] = c.max_residual;
    j["correspondences"] = StatsJson(c.correspondences);
    Json solves = Json::array();
    for (const SolverSummary& s : c.solves)
      solves.push_back(SolverSummaryJson(s, false));
    j["solves"] = solves;
    chunks.push_back(j);
    local_total.Add(c.correspondences);
  }
  report["local"] = {{"chunks", static_cast<int>(result.chunks.size())},
                     {"correspondences", StatsJson(local_total)}};
  auto level_json = [](const LevelSummary& l) {
    Json j;
    j["poses"] = l.num_poses;
    j["sparse_correspondences"] = l.num_sparse;
    j["dense_pairs"] = l.num_dense_pairs;
    j["max_residual_m"] = l.max_residual;
    j["applied"] = l.applied;
    if (!l.message.empty()) j["message"] = l.message;
    j["correspondences"] = StatsJson(l.correspondences);
    Json solves = Json::array();
    for (const SolverSummary& s : l.solves)
      solves.push_back(SolverSummaryJson(s, false));
    j["solves"] = solves;
    return j;
  };
  report["global"] = level_json(result.global);
  report["refine"] = level_json(result.refine);
  report["chunks"] = chunks;
  Json invalid = Json::array();
  for (const FrameResult& f : result.frames) {
    if (!f.valid) invalid.push_back({{"frame", f.index}, {"reason", f.reason}});
  }
  report["invalid"] = invalid;
  report["fusion"] = fusion;
  // Every key of the run's effective config (`bundlekit config --dump`).
  report["config"] = config_yaml;
  BUNDLE_RETURN_IF_ERROR(CheckInterrupt(
      "during evaluation; trajectory.txt and mesh.ply are complete; the "
      "reports were not written"));
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "report.json"),
                                             report.dump(2) + "\n"));
  return WriteReconstructReport(JoinPath(args.out, "report.html"), report,
                                result, ground_truth, estimate, views);
}

}  // namespace

void AddReconstructCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "reconstruct",
      "Hierarchical bundling + TSDF fusion of a sequence (no SEQUENCE: the "
      "built-in synthetic scene): trajectory.txt, mesh.ply, report.json");
  auto args = std::make_shared<ReconstructArgs>();
  sub->add_option("sequence", args->sequence,
                  "Sequence folder or file (TUM, ICL-NUIM, 7-Scenes, Redwood, "
                  ".sens); omitted: the synthetic scene");
  sub->add_option("--out", args->out, "Output folder")
      ->check(OutputFolder())
      ->required();
  sub->add_option("--config", args->config,
                  "YAML config (default: the embedded configs/default.yaml)")
      ->check(ReadableFile());
  sub->add_option("--set", args->sets, "Override a config key: key=value")
      ->take_all();
  AddSequenceOptions(sub, &args->sequence_options);
  AddFrameCountOption(
      sub, "--frames", &args->frames,
      "Use the first N frames (0 = all; synthetic: its length)");
  sub->add_flag("--save-problem", args->save_problem,
                "Also write the global bundling problem (global_problem.bin)");
  AddThreadsOption(sub, &args->threads, "Threads (0 = all)");
  sub->add_flag("--quiet", args->quiet, "No progress or summary");
  sub->add_flag("--strict", args->strict,
                "Fail the run on a bad frame (unreadable or unusable images) "
                "instead of skipping and reporting it");
  AddVerboseFlag(sub);
  sub->add_option("--chunks", args->chunks,
                  "Shard run: only the frame and chunk stages of chunks A:B "
                  "(A <= chunk < B), written to OUT/chunks.bin + shard.json "
                  "(bundlekit plan prints the ranges)");
  sub->add_option("--from-shards", args->from_shards,
                  "Run the global stage, refinement and fusion from shard "
                  "folders (or chunks.bin files) that together hold every "
                  "chunk once")
      ->take_all();
  sub->callback([args, exit_code] {
    *exit_code = ReportStatus("reconstruct", RunReconstruct(*args));
  });
}

namespace {

struct PlanArgs {
  ReconstructArgs run;
  int shards = 0;
  int chunks_per_shard = 0;
};

// bundlekit plan: the chunk ranges of N shards, one "A:B" line each.
Status RunPlan(const PlanArgs& args) {
  if ((args.shards > 0) == (args.chunks_per_shard > 0) || args.shards < 0 ||
      args.chunks_per_shard < 0) {
    return InvalidArgument(
        "give exactly one of --shards N or --chunks-per-shard K (> 0)");
  }
  PipelineOptions options;
  std::string config_yaml;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args.run, &options, &config_yaml));
  const SyntheticSequence* synthetic = nullptr;
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenRunSequence(args.run, options, &synthetic);
  if (!reader.ok()) return reader.status();
  BundlingRunOptions run;
  run.max_frames = args.run.frames;
  StatusOr<int> num_frames = NumBundlingFrames(**reader, run);
  if (!num_frames.ok()) return num_frames.status();
  const std::vector<ChunkRange> plan =
      PlanChunks(*num_frames, options.bundling);
  const std::vector<std::pair<int, int>> shards = PlanShards(
      static_cast<int>(plan.size()), args.shards, args.chunks_per_shard);
  std::cerr << "# " << *num_frames << " frames, " << plan.size()
            << " chunks of " << options.bundling.chunk_size
            << " frames (overlap " << options.bundling.chunk_overlap << "), "
            << shards.size() << " shards\n";
  for (const auto& [a, b] : shards) std::cout << a << ":" << b << "\n";
  return Status::Ok();
}

}  // namespace

void AddPlanCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "plan",
      "Print the chunk ranges of a sharded reconstruction, one A:B line per "
      "shard (for reconstruct --chunks A:B)");
  auto args = std::make_shared<PlanArgs>();
  sub->add_option("sequence", args->run.sequence,
                  "Sequence folder or file; omitted: the synthetic scene");
  sub->add_option("--shards", args->shards, "Number of shards");
  sub->add_option("--chunks-per-shard", args->chunks_per_shard,
                  "Chunks per shard (instead of --shards)");
  sub->add_option("--config", args->run.config, "YAML config");
  sub->add_option("--set", args->run.sets, "Override a config key: key=value")
      ->take_all();
  AddSequenceOptions(sub, &args->run.sequence_options);
  sub->add_option("--frames", args->run.frames, "Use the first N frames");
  sub->callback(
      [args, exit_code] { *exit_code = ReportStatus("plan", RunPlan(*args)); });
}

}  // namespace bundle
