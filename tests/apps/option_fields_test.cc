// apps/option_fields.h: every key registered once. configs/default.yaml is
// generated from the lists (a checked-in file that drifts fails here), a
// config is read through them with Config's one grammar, and --explain
// describes a key from them.
#include "apps/option_fields.h"

#include <string>

#include <gtest/gtest.h>

#include "apps/pipeline_config.h"
#include "libbundle/io/config.h"
#include "libbundle/io/embedded_configs.h"
#include "libbundle/util/file_util.h"

namespace bundle {
namespace {

Status ReadSolver(const std::string& yaml, SolverOptions* options) {
  StatusOr<Config> config = Config::FromString(yaml, "s.yaml");
  if (!config.ok()) return config.status();
  BUNDLE_RETURN_IF_ERROR(ReadFields(&*config, "solver", options));
  return config->CheckAllConsumed();
}

TEST(OptionFields, CheckedInDefaultYamlIsTheGeneratedOne) {
  StatusOr<std::string> file = ReadFileToString(std::string(BUNDLE_SOURCE_DIR) +
                                                "/configs/default.yaml");
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  EXPECT_EQ(*file, DefaultConfigYaml())
      << "configs/default.yaml drifted from apps/option_fields.h; run "
         "scripts/update_default_config.sh";
  const EmbeddedConfigFile* embedded = FindEmbeddedConfig("default.yaml");
  ASSERT_NE(embedded, nullptr);
  EXPECT_EQ(std::string(embedded->contents), DefaultConfigYaml());
}

TEST(OptionFields, DefaultYamlReadsBackToTheDefaults) {
  StatusOr<Config> config =
      Config::FromString(DefaultConfigYaml(), "default.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  PipelineOptions pipeline;
  TrackerOptions tracking;
  ASSERT_TRUE(ReadWholeConfig(&*config, &pipeline, &tracking).ok());
  EXPECT_EQ(OptionsYaml(pipeline, tracking),
            OptionsYaml(PipelineOptions(), TrackerOptions()));
}

TEST(OptionFields, SolverKeysUseConfigsGrammar) {
  SolverOptions options;
  ASSERT_TRUE(ReadSolver("solver:\n  type: levenberg_marquardt\n"
                         "  linear: cholmod\n  loss: huber\n"
                         "  loss_scale: 0.5\n  pcg_max_iterations: 150\n"
                         "  lm_geodesic_acceleration: yes\n"
                         "  lm_damping_update: delayed_gratification\n",
                         &options)
                  .ok());
  EXPECT_EQ(options.type, SolverType::kLevenbergMarquardt);
  EXPECT_EQ(options.linear, LinearSolverType::kCholmod);
  EXPECT_TRUE(options.override_loss);
  EXPECT_EQ(options.loss.type, LossType::kHuber);
  EXPECT_EQ(options.loss.scale, 0.5);
  EXPECT_EQ(options.pcg_max_iterations, 150);
  EXPECT_TRUE(options.lm_geodesic_acceleration);
  EXPECT_EQ(options.lm_damping_update, LmDampingUpdate::kDelayedGratification);
  ASSERT_TRUE(ReadSolver("solver:\n  loss: problem\n", &options).ok());
  EXPECT_FALSE(options.override_loss);

  EXPECT_EQ(ReadSolver("solver:\n  linear: qr\n", &options).message(),
            "solver.linear = 'qr'; must be one of pcg, cholmod, dense "
            "(s.yaml:2)");
  EXPECT_EQ(ReadSolver("solver:\n  pcg_matrix_free: 1\n", &options).message(),
            "solver.pcg_matrix_free: expected true or false, got '1' "
            "(s.yaml:2)");
  EXPECT_EQ(ReadSolver("solver:\n  max_iterations: many\n", &options).message(),
            "solver.max_iterations: expected an integer, got 'many' "
            "(s.yaml:2)");
  EXPECT_EQ(ReadSolver("solver:\n  loss: l1\n", &options).message(),
            "solver.loss = 'l1'; must be one of problem, l2, huber, cauchy, "
            "tukey (s.yaml:2)");
  const std::string unknown =
      ReadSolver("solver:\n  iterations: 3\n", &options).message();
  EXPECT_NE(unknown.find("unknown config key 'solver.iterations' (s.yaml:2)"),
            std::string::npos)
      << unknown;
}

TEST(OptionFields, RangeChecksNameKeyValueAndOrigin) {
  StatusOr<Config> config =
      Config::FromString("bundling:\n  num_threads: -3\n", "r.yaml");
  ASSERT_TRUE(config.ok());
  PipelineOptions pipeline;
  const Status status = ReadWholeConfig(&*config, &pipeline, nullptr);
  EXPECT_NE(status.message().find("bundling.num_threads = -3"),
            std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("(r.yaml:2)"), std::string::npos)
      << status.message();
  config = Config::FromString("synth:\n  seed: -1\n", "r.yaml");
  ASSERT_TRUE(config.ok());
  EXPECT_EQ(ReadWholeConfig(&*config, &pipeline, nullptr).message(),
            "synth.seed = -1; must be >= 0 (r.yaml:2)");
}

// Keys map one to one to fields: write_mesh <-> PipelineOptions::write_mesh;
// the old key mesh.write is an error naming the new one.
TEST(OptionFields, RenamedKeysNameTheirNewKey) {
  StatusOr<Config> config = Config::FromString("write_mesh: false\n", "r.yaml");
  ASSERT_TRUE(config.ok());
  PipelineOptions pipeline;
  ASSERT_TRUE(ReadWholeConfig(&*config, &pipeline, nullptr).ok());
  EXPECT_FALSE(pipeline.write_mesh);
  config = Config::FromString("mesh:\n  write: false\n", "r.yaml");
  ASSERT_TRUE(config.ok());
  const Status status = ReadWholeConfig(&*config, &pipeline, nullptr);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("mesh.write was renamed to write_mesh"),
            std::string::npos)
      << status.message();
}

TEST(OptionFields, ExplainNamesValueKindAndDoc) {
  StatusOr<std::string> text =
      ExplainKey("tsdf.voxel_size", PipelineOptions(), TrackerOptions());
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text,
            "tsdf.voxel_size: 0.01\n  a number\n  m (0.004 for detail)\n");
  text = ExplainKey("local.solver.type", PipelineOptions(), TrackerOptions());
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("one of gauss_newton, levenberg_marquardt"),
            std::string::npos)
      << *text;
  text = ExplainKey("frames.depth", PipelineOptions(), TrackerOptions());
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("frames.depth.min_depth: 0.1"), std::string::npos)
      << *text;
  EXPECT_FALSE(
      ExplainKey("tsdf.voxel", PipelineOptions(), TrackerOptions()).ok());
}

}  // namespace
}  // namespace bundle
