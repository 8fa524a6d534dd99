// Config -> options of `bundlekit reconstruct`: one Get per field, keys named
// as the fields (STYLE.md). Sections: frames, features, matching, filters
// (the front end), bundling, local, global, refine (the bundler; each level
// has a solver: subsection taking every SetSolverOption key), tsdf, mesh, and
// synth (the built-in scene used when no sequence is given).
#ifndef APPS_PIPELINE_CONFIG_H_
#define APPS_PIPELINE_CONFIG_H_

#include <string>

#include "libbundle/bundling/bundling_options.h"
#include "libbundle/io/config.h"
#include "libbundle/synth/synthetic_sequence.h"
#include "libbundle/tracking/tracker.h"
#include "libbundle/tsdf/marching_cubes.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"
#include "solvers/solver_options.h"

namespace bundle {

struct PipelineOptions {
  BundlingOptions bundling;
  TsdfOptions tsdf;
  MarchingCubesOptions mesh;
  // The built-in scene: a short loop with Kinect noise by default.
  SyntheticSequenceOptions synth;
  // Write mesh.ply (the TSDF stage runs only then).
  bool write_mesh = true;

  PipelineOptions();
  // Validates every part; the message names the key.
  bool Validate(std::string* error) const;
};

// Reads every section into *options (absent keys keep their defaults). Type
// errors name key and origin; unknown keys are left for CheckAllConsumed.
// The front-end sections go through apps/front_end_config.h.
Status ReadPipelineOptions(Config* config, PipelineOptions* options);

// The whole config a bundlekit command is given, read and checked the same
// way by every command (reconstruct, track, match): every section above and
// tracking: (apps/tracking_config.h) into *pipeline and *tracking (nullptr:
// read, checked and dropped), then CheckAllConsumed (unknown keys) and both
// Validate()s (tracking.tsdf = pipeline->tsdf). InvalidArgument naming the
// key and its origin.
Status ReadWholeConfig(Config* config, PipelineOptions* pipeline,
                       TrackerOptions* tracking);

// Reads every SetSolverOption key present under `section`.solver (e.g.
// "global.solver.type"; the root section reads "solver.type"). Bad values
// give InvalidArgument naming the key, the allowed values and the origin.
Status ReadSolverSection(const ConfigSection& section, SolverOptions* solver);

}  // namespace bundle

#endif  // APPS_PIPELINE_CONFIG_H_
