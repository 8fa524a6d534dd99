// The controller of DESIGN.md's job 1 (`bundlekit reconstruct`): a short
// driver over the stages of a batch reconstruction, each a library call with
// plain values between them (COLMAP's controllers):
//
//   bundling (RunBundling, or BundleChunks over precomputed chunk results,
//   e.g. read back from shards) -> fusion (FuseFrames into a TsdfVolume)
//   -> meshing (ExtractMesh) -> evaluation against ground truth (ATE, RPE,
//   and the mesh against a ground-truth surface when one is given).
//
// The result is a value (ReconstructionResult) whose ToJson is report.json.
// What the caller does between the stages (write trajectory.txt before
// fusion, stop on a signal with a message naming what was written, render
// views of the volume) goes through a ReconstructionObserver.
#ifndef LIBBUNDLE_CONTROLLERS_RECONSTRUCTION_CONTROLLER_H_
#define LIBBUNDLE_CONTROLLERS_RECONSTRUCTION_CONTROLLER_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/bundling/bundler.h"
#include "libbundle/bundling/reconstruction.h"
#include "libbundle/eval/mesh_eval.h"
#include "libbundle/eval/trajectory_eval.h"
#include "libbundle/geometry/triangle_mesh.h"
#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"

namespace bundle {

struct ReconstructionOptions {
  BundlingOptions bundling;
  TsdfOptions tsdf;
  MarchingCubesOptions mesh;
  // Fuse and mesh (write_mesh); false: bundling and evaluation only.
  bool fuse = true;
  // Threads of fusion's preprocessing (<= 0: all); the stages' own options
  // carry theirs.
  int num_threads = 0;
  // Frames of the reader to use (from the start); <= 0 = all.
  int max_frames = 0;
  // Progress lines on stderr (only on a TTY; util/progress.h).
  bool show_progress = true;

  // Validates every part; the message names the key.
  bool Validate(std::string* error) const;
};

// What the run is given besides the options and the reader.
struct ReconstructionInput {
  // report.json's "sequence" (the path given, or "synthetic").
  std::string sequence_name;
  // The run's effective config as text, copied into report.json's "config"
  // (the library does not read it).
  std::string config_yaml;
  // The ground-truth surface in the ground truth's world (the synthetic
  // scene's); nullptr: no mesh evaluation. Must outlive Run.
  const TriangleMesh* gt_mesh = nullptr;
  // The results of every chunk of PlanChunks(num_frames, options.bundling),
  // in order (from shards): bundling starts at the global stage.
  std::optional<std::vector<ChunkResult>> chunks;
};

// ATE, RPE per frame and the mesh against gt_mesh; each absent when it could
// not be computed (no ground truth, no overlap, no mesh).
struct ReconstructionEvaluation {
  std::optional<AteResult> ate;
  std::optional<RpeResult> rpe;
  std::optional<MeshEvalResult> mesh;
};

struct ReconstructionResult {
  // From ReconstructionInput and the reader's SequenceInfo.
  std::string sequence_name;
  std::string format;
  std::string camera;
  std::string config_yaml;
  BundlingResult bundling;
  // One pose per bundled frame (invalid ones at identity, valid = false),
  // and the ground truth of the frames that have one.
  Trajectory estimate;
  Trajectory ground_truth;
  // Set when the fusion and meshing stages ran (options.fuse).
  bool fused = false;
  FusionSummary fusion;
  TriangleMesh mesh;
  ReconstructionEvaluation evaluation;
  double tsdf_s = 0.0;   // fusion
  double mesh_s = 0.0;   // marching cubes
  double total_s = 0.0;  // the whole Run

  // The report.json object of `bundlekit reconstruct`: summary, evaluation,
  // times, local/global/refine levels with their solves and term weights,
  // chunks, invalid frames, fusion and the config, in that order.
  nlohmann::ordered_json ToJson() const;
};

// The stages of a run, as the observer is told about them.
enum class ReconstructionStage { kBundling, kFusion, kMeshing };

// The caller's hooks between the stages. Each returns the status the run
// goes on with: Ok continues, anything else stops Run with it.
class ReconstructionObserver {
 public:
  virtual ~ReconstructionObserver() = default;
  // Before a stage that reads the sequence (bundling, fusion).
  virtual void BeforeStage(ReconstructionStage stage) {}
  // After `stage` ended with `status` (its own outcome, Ok or not); returns
  // the status to go on with (e.g. an interrupt named by the caller).
  virtual Status AfterStage(ReconstructionStage stage, const Status& status) {
    return status;
  }
  // Poses and trajectories are set (result.bundling, estimate,
  // ground_truth); fusion comes next.
  virtual Status OnBundled(const ReconstructionResult& result) {
    return Status::Ok();
  }
  // The volume and its mesh (result.mesh) before the volume is dropped.
  virtual Status OnMeshed(const ReconstructionResult& result,
                          const TsdfVolume& volume) {
    return Status::Ok();
  }
};

class ReconstructionController {
 public:
  explicit ReconstructionController(const ReconstructionOptions& options);

  // Runs every stage over `reader` (input.chunks: from the global stage
  // on), telling `observer` (may be nullptr) between them. Errors:
  // InvalidArgument for invalid options (Validate), the bundler's
  // (InvalidArgument, DataError, Cancelled), DataError when no frame got a
  // pose, fusion's (the TSDF memory budget, InternalError for std::bad_alloc
  // naming tsdf.voxel_size), meshing's, and whatever the observer returns.
  StatusOr<ReconstructionResult> Run(const SequenceReader& reader,
                                     ReconstructionInput input,
                                     ReconstructionObserver* observer) const;

  // The frame and chunk stages of chunks [first_chunk, end_chunk) of
  // PlanChunks over the frames Run would use (RunChunkStages): a shard's
  // chunk results, for a later Run with input.chunks holding every chunk.
  StatusOr<std::vector<ChunkResult>> RunChunks(const SequenceReader& reader,
                                               int first_chunk,
                                               int end_chunk) const;

 private:
  BundlingRunOptions RunOptions() const;
  StatusOr<BundlingResult> Bundle(
      const SequenceReader& reader,
      std::optional<std::vector<ChunkResult>> chunks,
      ReconstructionObserver* observer) const;
  Status FuseAndMesh(const SequenceReader& reader,
                     ReconstructionObserver* observer,
                     ReconstructionResult* result) const;
  void Evaluate(const TriangleMesh* gt_mesh,
                ReconstructionResult* result) const;

  const ReconstructionOptions options_;
};

}  // namespace bundle

#endif  // LIBBUNDLE_CONTROLLERS_RECONSTRUCTION_CONTROLLER_H_
