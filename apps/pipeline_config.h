// Config -> options of the bundlekit commands. The keys, their fields and
// docs are listed once, in apps/option_fields.h. Sections: frames,
// features, matching, filters (the front end), bundling, local, global,
// refine (the bundler; each level has a solver: subsection), tsdf, mesh,
// tracking (`bundlekit track`) and synth (the built-in scene used when no
// sequence is given).
#ifndef APPS_PIPELINE_CONFIG_H_
#define APPS_PIPELINE_CONFIG_H_

#include <string>
#include <vector>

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

// The whole config a bundlekit command is given, read and checked the same
// way by every command (reconstruct, track, match, compare): every section
// of apps/option_fields.h into *pipeline and *tracking (nullptr: read,
// checked and dropped), then CheckAllConsumed (unknown keys) and both
// Validate()s (tracking.tsdf = pipeline->tsdf). InvalidArgument naming the
// key, the bad value, the allowed values and its origin.
Status ReadWholeConfig(Config* config, PipelineOptions* pipeline,
                       TrackerOptions* tracking);

// Reads every solver key present under `section`.solver (e.g.
// "global.solver.type"; the root section reads "solver.type"). Bad values
// give InvalidArgument naming the key, the allowed values and the origin.
Status ReadSolverSection(const ConfigSection& section, SolverOptions* solver);

// A command's config: configs/default.yaml as embedded at build time, then
// the file `config_path` (when not empty) layered on top, then `overrides`
// ("key=value", --set), read by ReadWholeConfig.
struct CommandConfig {
  PipelineOptions pipeline;
  TrackerOptions tracking;
  // Every key with its effective value (OptionsYaml), before the command's
  // own flags (--threads, ...) are applied.
  std::string effective_yaml;
};
StatusOr<CommandConfig> LoadCommandConfig(
    const std::string& config_path, const std::vector<std::string>& overrides);

// Every key of `pipeline` and `tracking` as commented YAML, in
// default.yaml's order: the effective config of a run (`bundlekit config
// --dump`, report.json) or, for default-constructed options, the text of
// configs/default.yaml (DefaultConfigYaml).
std::string OptionsYaml(const PipelineOptions& pipeline,
                        const TrackerOptions& tracking);
// configs/default.yaml as the options' defaults generate it.
std::string DefaultConfigYaml();

// `bundlekit config --explain KEY`: the key's value in these options, what
// it must be and its doc; for a section, every key under it. NotFound for
// a key that is neither.
StatusOr<std::string> ExplainKey(const std::string& key,
                                 const PipelineOptions& pipeline,
                                 const TrackerOptions& tracking);

}  // namespace bundle

#endif  // APPS_PIPELINE_CONFIG_H_
