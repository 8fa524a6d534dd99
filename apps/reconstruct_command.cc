// bundlekit reconstruct: the whole offline pipeline (DESIGN.md job 1), run by
// the library's ReconstructionController (libbundle/controllers) — writing
// trajectory.txt, mesh.ply, report.json, report.html and, with --save-problem,
// global_problem.bin (WriteBundleProblem). Sharded: --chunks A:B runs the
// frame and chunk stages of chunks [A, B) into a shard folder; --from-shards
// runs the rest from the shards of every chunk (apps/shards.h); `bundlekit
// plan` prints the ranges.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/interruptible_reader.h"
#include "apps/pipeline_config.h"
#include "apps/reconstruct_report.h"
#include "apps/sequence_options.h"
#include "apps/shards.h"
#include "apps/third_party_log.h"
#include "apps/tracking_config.h"
#include "libbundle/bundling/bundler.h"
#include "libbundle/controllers/reconstruction_controller.h"
#include "libbundle/io/bundle_problem_io.h"
#include "libbundle/io/camera_presets.h"
#include "libbundle/io/config.h"
#include "libbundle/io/ply.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/interrupt.h"

namespace bundle {
namespace {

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

// report.json's and shard.json's name of the sequence.
std::string SequenceName(const ReconstructArgs& args) {
  return args.sequence.empty() ? "synthetic" : args.sequence;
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
                const ReconstructionController& controller,
                const BundlingOptions& bundling, int num_frames,
                const std::string& fingerprint) {
  const int num_chunks =
      static_cast<int>(PlanChunks(num_frames, bundling).size());
  StatusOr<std::pair<int, int>> range =
      ParseChunkRange(args.chunks, num_chunks);
  if (!range.ok()) return range.status();
  StatusOr<std::vector<ChunkResult>> chunks =
      controller.RunChunks(frames, range->first, range->second);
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
  BUNDLE_RETURN_IF_ERROR(WriteShardFolder(args.out, SequenceName(args), shard));
  if (!args.quiet) {
    std::cout << "shard: chunks " << range->first << ":" << range->second
              << " of " << num_chunks << " in "
              << JoinPath(args.out, "chunks.bin") << "\n";
  }
  return Status::Ok();
}

ReconstructionOptions ControllerOptions(const ReconstructArgs& args,
                                        const PipelineOptions& options) {
  ReconstructionOptions controller;
  controller.bundling = options.bundling;
  controller.tsdf = options.tsdf;
  controller.mesh = options.mesh;
  controller.fuse = options.write_mesh;
  controller.num_threads = args.threads;
  controller.max_frames = args.frames;
  controller.show_progress = !args.quiet;
  return controller;
}

// What reconstruct does between the controller's stages: stops on a signal
// or (--strict) a bad frame with a message naming what was written, writes
// trajectory.txt (and global_problem.bin) before fusion and mesh.ply after
// meshing, and puts back what trajectory.txt held before when a later stage
// fails (fusion past the TSDF memory budget).
class ReconstructOutputs : public ReconstructionObserver {
 public:
  ReconstructOutputs(const ReconstructArgs& args, InterruptibleReader* frames)
      : args_(args), frames_(frames) {}

  void BeforeStage(ReconstructionStage stage) override {
    if (stage == ReconstructionStage::kFusion) frames_->Reset();
  }

  Status AfterStage(ReconstructionStage stage, const Status& status) override {
    const bool failed = !status.ok() && status.code() != StatusCode::kCancelled;
    switch (stage) {
      case ReconstructionStage::kBundling:
        BUNDLE_RETURN_IF_ERROR(
            CheckStageInterrupt("bundling", *frames_,
                                "nothing was written; files already in " +
                                    args_.out + " are unchanged"));
        BUNDLE_RETURN_IF_ERROR(status);
        return CheckStrict(args_, *frames_, "nothing was written");
      case ReconstructionStage::kFusion:
        if (failed) return RunFailed(status);
        return CheckStageInterrupt("fusion", *frames_,
                                   "trajectory.txt is complete; mesh.ply and "
                                   "the reports were not written");
      case ReconstructionStage::kMeshing:
        if (failed) return RunFailed(status);
        return CheckInterrupt(
            "during meshing; trajectory.txt is complete; mesh.ply and the "
            "reports were not written");
    }
    return status;
  }

  Status OnBundled(const ReconstructionResult& result) override {
    if (!args_.quiet) {
      const DepthOffsetEstimate& e = result.bundling.depth_timing;
      std::cout << "depth timing: stamped offset "
                << FormatDouble(1e3 * e.stamped_offset_s, 3)
                << " ms, correction "
                << FormatDouble(1e3 * e.applied_correction_s, 3) << " ms ("
                << e.reason << ")\n";
    }
    for (const FrameResult& f : result.bundling.frames) {
      if (!f.valid && !args_.quiet) {
        std::cerr << "bundlekit reconstruct: "
                  << InvalidFrameLine(f.index, f.reason) << "\n";
      }
    }
    // Written before fusion so that an interrupt there keeps it.
    earlier_trajectory_ = ReadFileToString(TrajectoryPath());
    BUNDLE_RETURN_IF_ERROR(
        WriteTumTrajectory(TrajectoryPath(), result.estimate));
    if (!args_.save_problem) return Status::Ok();
    return WriteBundleProblem(JoinPath(args_.out, "global_problem.bin"),
                              result.bundling.global_problem);
  }

  Status OnMeshed(const ReconstructionResult& result,
                  const TsdfVolume& volume) override {
    BUNDLE_RETURN_IF_ERROR(
        WritePly(JoinPath(args_.out, "mesh.ply"), result.mesh));
    views_ =
        RenderReconstructionViews(volume, frames_->info().camera,
                                  result.bundling.frames, 3, args_.threads);
    return Status::Ok();
  }

  // Ray casts of the volume for report.html (empty without fusion).
  const std::vector<ReportImage>& views() const { return views_; }

 private:
  std::string TrajectoryPath() const {
    return JoinPath(args_.out, "trajectory.txt");
  }

  // `failure` with trajectory.txt put back as the earlier run left it (or
  // removed when there was none).
  Status RunFailed(const Status& failure) const {
    std::string undo;
    if (earlier_trajectory_.ok()) {
      const Status restored =
          WriteFileAtomically(TrajectoryPath(), *earlier_trajectory_);
      undo = restored.ok() ? "; trajectory.txt was restored to the earlier "
                             "run's"
                           : "; " + restored.message();
    } else {
      std::remove(TrajectoryPath().c_str());
      undo = "; nothing was written";
    }
    return Status(failure.code(), failure.message() + undo);
  }

  const ReconstructArgs& args_;
  InterruptibleReader* frames_;
  StatusOr<std::string> earlier_trajectory_ = NotFound("not read yet");
  std::vector<ReportImage> views_;
};

void PrintEvaluation(const ReconstructionEvaluation& eval) {
  if (eval.ate) {
    std::cout << "ATE RMSE " << eval.ate->translation.rmse * 100.0
              << " cm over " << eval.ate->translation.count << " frames\n";
  }
  if (eval.mesh) {
    std::cout << "mesh accuracy mean " << eval.mesh->accuracy.mean * 100.0
              << " cm, completeness " << eval.mesh->completeness << "\n";
  }
}

Status RunReconstruct(const ReconstructArgs& args) {
  PipelineOptions options;
  ReconstructionInput input;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options, &input.config_yaml));
  if (!args.chunks.empty() && !args.from_shards.empty()) {
    return InvalidArgument(
        "--chunks and --from-shards exclude each other (a shard run writes "
        "chunk results; a run from shards reads them)");
  }
  const SyntheticSequence* synthetic = nullptr;
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenRunSequence(args, options, &synthetic);
  if (!opened.ok()) return opened.status();
  const SequenceReader& reader = **opened;
  StatusOr<int> num_frames = NumBundlingFrames(reader, {args.frames, false});
  if (!num_frames.ok()) return num_frames.status();
  const std::string fingerprint =
      ShardFingerprint(reader, *num_frames, input.config_yaml);
  // Shards are read and checked before anything is written.
  if (!args.from_shards.empty()) {
    StatusOr<std::vector<ChunkResult>> read = ReadShards(
        args.from_shards, fingerprint,
        static_cast<int>(PlanChunks(*num_frames, options.bundling).size()));
    if (!read.ok()) return read.status();
    input.chunks = std::move(*read);
  }
  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
  // SIGINT/SIGTERM stop the run at the next frame or stage (interrupt.h);
  // outputs already written stay complete, the others untouched.
  InstallInterruptHandlers();
  InterruptibleReader frames(&reader);
  const ReconstructionController controller(ControllerOptions(args, options));
  if (!args.chunks.empty()) {
    return RunShard(args, frames, controller, options.bundling, *num_frames,
                    fingerprint);
  }
  input.sequence_name = SequenceName(args);
  const TriangleMesh gt_mesh = synthetic ? synthetic->GtMesh() : TriangleMesh();
  if (synthetic != nullptr) input.gt_mesh = &gt_mesh;
  ReconstructOutputs outputs(args, &frames);
  StatusOr<ReconstructionResult> result =
      controller.Run(frames, std::move(input), &outputs);
  if (!result.ok()) return result.status();
  if (!args.quiet) PrintEvaluation(result->evaluation);
  BUNDLE_RETURN_IF_ERROR(CheckInterrupt(
      "during evaluation; trajectory.txt and mesh.ply are complete; the "
      "reports were not written"));
  const nlohmann::ordered_json report = result->ToJson();
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "report.json"),
                                             report.dump(2) + "\n"));
  return WriteReconstructReport(JoinPath(args.out, "report.html"), report,
                                result->bundling, result->ground_truth,
                                result->estimate, outputs.views());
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
