#include "apps/pipeline_config.h"

#include "apps/option_fields.h"

namespace bundle {

PipelineOptions::PipelineOptions() {
  synth.num_frames = 60;
  synth.sensor = SensorOptions::Kinect();
  // The value configs/default.yaml has always set (BundlingOptions leaves
  // it empty, which means refine.dense_pixel_stride, also 2).
  bundling.refine.dense_level_strides = {2};
}

bool PipelineOptions::Validate(std::string* error) const {
  if (!bundling.Validate(error) || !tsdf.Validate(error) ||
      !mesh.Validate(error)) {
    return false;
  }
  return synth.Validate(error);
}

Status ReadSolverSection(const ConfigSection& section, SolverOptions* solver) {
  return ReadFields(section.config(), section.Key("solver"), solver);
}

namespace {

// Keys that were renamed: using one is an error naming the new key.
Status CheckRenamedKeys(const Config& config) {
  const std::pair<const char*, const char*> renamed[] = {
      {"mesh.write", "write_mesh"}};
  for (const auto& [old_key, new_key] : renamed) {
    if (config.Has(old_key)) {
      return InvalidArgument(std::string(old_key) + " was renamed to " +
                             new_key +
                             " (the key of PipelineOptions::" + new_key + ")");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ReadWholeConfig(Config* config, PipelineOptions* pipeline,
                       TrackerOptions* tracking) {
  BUNDLE_RETURN_IF_ERROR(CheckRenamedKeys(*config));
  TrackerOptions scratch;
  TrackerOptions* track = tracking != nullptr ? tracking : &scratch;
  ConfigFieldReader reader(config, "");
  VisitFields(*pipeline, *track, reader);
  BUNDLE_RETURN_IF_ERROR(reader.status());
  BUNDLE_RETURN_IF_ERROR(config->CheckAllConsumed());
  BUNDLE_RETURN_IF_ERROR(ValidateOptions(*pipeline));
  track->tsdf = pipeline->tsdf;
  return ValidateOptions(*track);
}

StatusOr<CommandConfig> LoadCommandConfig(
    const std::string& config_path, const std::vector<std::string>& overrides) {
  Config config;
  BUNDLE_RETURN_IF_ERROR(config.AddEmbedded("default.yaml"));
  if (!config_path.empty()) BUNDLE_RETURN_IF_ERROR(config.AddFile(config_path));
  BUNDLE_RETURN_IF_ERROR(config.ApplyOverrides(overrides));
  CommandConfig result;
  BUNDLE_RETURN_IF_ERROR(
      ReadWholeConfig(&config, &result.pipeline, &result.tracking));
  result.effective_yaml = OptionsYaml(result.pipeline, result.tracking);
  return result;
}

std::string OptionsYaml(const PipelineOptions& pipeline,
                        const TrackerOptions& tracking) {
  PipelineOptions p = pipeline;
  TrackerOptions t = tracking;
  ConfigFieldWriter writer;
  VisitFields(p, t, writer);
  return writer.yaml();
}

std::string DefaultConfigYaml() {
  return "# bundlekit default configuration: BundleFusion's values (Dai et "
         "al. 2017)\n"
         "# unless a comment says otherwise. Keys map one-to-one to options "
         "fields\n"
         "# (STYLE.md). Generated from apps/option_fields.h by `bundlekit "
         "config\n"
         "# --dump-defaults`; edit the field lists, not this file.\n" +
         OptionsYaml(PipelineOptions(), TrackerOptions());
}

StatusOr<std::string> ExplainKey(const std::string& key,
                                 const PipelineOptions& pipeline,
                                 const TrackerOptions& tracking) {
  PipelineOptions p = pipeline;
  TrackerOptions t = tracking;
  ConfigFieldExplainer explainer(key);
  VisitFields(p, t, explainer);
  if (!explainer.text().empty()) return explainer.text();
  return NotFound("no config key or section '" + key +
                  "'; `bundlekit config --dump` lists every key");
}

}  // namespace bundle
