#include "libbundle/io/config.h"

#include <gtest/gtest.h>

#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::ScopedTempDir;
using testing::WriteTextFile;

enum class Linear { kPcg, kCholmod, kDense };

// A stand-in for a component's options struct, as the real ones look.
struct ExampleOptions {
  double voxel_size = 0.01;  // metres
  float truncation = 0.06f;  // metres
  int max_iterations = 10;
  int64_t seed = 1;
  bool use_color = true;
  std::string name = "default";
  std::vector<double> weights = {1.0};
  std::vector<int> levels;
  std::vector<std::string> tags;
  Linear linear = Linear::kPcg;
};

Status LoadExample(Config* config, ExampleOptions* options) {
  ConfigSection section = config->Section("example");
  section.Get("voxel_size", &options->voxel_size);
  section.Get("truncation", &options->truncation);
  section.Get("max_iterations", &options->max_iterations);
  section.Get("seed", &options->seed);
  section.Get("use_color", &options->use_color);
  section.Get("name", &options->name);
  section.Get("weights", &options->weights);
  section.Section("pyramid").Get("levels", &options->levels);
  section.Get("tags", &options->tags);
  section.GetEnum("linear", &options->linear,
                  {{"pcg", Linear::kPcg},
                   {"cholmod", Linear::kCholmod},
                   {"dense", Linear::kDense}});
  return config->CheckAllConsumed();
}

TEST(Config, ReadsNestedAndDottedKeysIntoOptions) {
  StatusOr<Config> config = Config::FromString(
      "example:\n"
      "  voxel_size: 0.004   # metres\n"
      "  truncation: 0.1\n"
      "  max_iterations: 25\n"
      "  seed: 12345678901\n"
      "  use_color: false\n"
      "  name: fine\n"
      "  weights: [1, 0.5, 2e-1]\n"
      "  tags: [a, 'b c']\n"
      "  linear: cholmod\n"
      "example.pyramid.levels: [4, 2, 1]\n",
      "test.yaml");
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  ExampleOptions options;
  const Status status = LoadExample(&*config, &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(options.voxel_size, 0.004);
  EXPECT_EQ(options.truncation, 0.1f);
  EXPECT_EQ(options.max_iterations, 25);
  EXPECT_EQ(options.seed, 12345678901LL);
  EXPECT_FALSE(options.use_color);
  EXPECT_EQ(options.name, "fine");
  EXPECT_EQ(options.weights, (std::vector<double>{1, 0.5, 0.2}));
  EXPECT_EQ(options.levels, (std::vector<int>{4, 2, 1}));
  EXPECT_EQ(options.tags, (std::vector<std::string>{"a", "b c"}));
  EXPECT_EQ(options.linear, Linear::kCholmod);
  EXPECT_EQ(config->Origin("example.max_iterations"), "test.yaml:4");
  EXPECT_TRUE(config->HasSection("example"));
  EXPECT_FALSE(config->HasSection("exam"));
}

TEST(Config, AbsentKeysKeepDefaults) {
  StatusOr<Config> config = Config::FromString("", "empty.yaml");
  ASSERT_TRUE(config.ok());
  ExampleOptions options;
  ASSERT_TRUE(LoadExample(&*config, &options).ok());
  EXPECT_EQ(options.voxel_size, 0.01);
  EXPECT_EQ(options.name, "default");
  EXPECT_EQ(options.linear, Linear::kPcg);
}

TEST(Config, FromFileReportsFileAndLine) {
  ScopedTempDir dir;
  const std::string path = dir.File("default.yaml");
  WriteTextFile(path,
                "# comment\n"
                "example:\n"
                "  voxel_size: abc\n");
  StatusOr<Config> config = Config::FromFile(path);
  ASSERT_TRUE(config.ok());
  double voxel_size = 0.01;
  const Status status = config->Get("example.voxel_size", &voxel_size);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(),
            "example.voxel_size: expected a number, got "
            "'abc' (" +
                path + ":3)");
  EXPECT_EQ(voxel_size, 0.01);
  // A missing config file is a usage error (exit code 2) naming the file.
  StatusOr<Config> missing = Config::FromFile(dir.File("missing.yaml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.status().message().find("missing.yaml"), std::string::npos);
}

struct TypeErrorCase {
  const char* yaml;
  const char* expected;
};

TEST(Config, WrongTypesAreReportedByCheckAllConsumedToo) {
  const TypeErrorCase cases[] = {
      {"example: {voxel_size: [1, 2]}",
       "example.voxel_size: expected a number, got a list (t.yaml:1)"},
      {"example:\n  voxel_size: .nan\n",
       "example.voxel_size: expected a number, got '.nan' (t.yaml:2)"},
      {"example:\n  truncation: 1e60\n",
       "example.truncation: expected a number, got '1e60'"},
      {"example:\n  max_iterations: 2.5\n",
       "example.max_iterations: expected an integer, got '2.5' (t.yaml:2)"},
      {"example:\n  max_iterations: 99999999999\n",
       "expected an integer, got '99999999999'"},
      {"example:\n  use_color: maybe\n",
       "example.use_color: expected true or false, got 'maybe'"},
      {"example:\n  name: [a]\n",
       "example.name: expected a string, got a list"},
      {"example:\n  name:\n", "example.name: expected a string, got an empty"},
      {"example:\n  weights: 3\n",
       "example.weights: expected a list of numbers, got '3'"},
      {"example:\n  weights: [1, x]\n",
       "expected a list of numbers, got 'x' at position 1 (t.yaml:2)"},
      {"example:\n  linear: cg\n",
       "example.linear: expected one of pcg, cholmod or dense, got 'cg' "
       "(t.yaml:2)"},
  };
  for (const TypeErrorCase& c : cases) {
    StatusOr<Config> config = Config::FromString(c.yaml, "t.yaml");
    ASSERT_TRUE(config.ok()) << c.yaml << config.status().ToString();
    ExampleOptions options;
    const Status status = LoadExample(&*config, &options);
    ASSERT_FALSE(status.ok()) << c.yaml;
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(status.message().find(c.expected), std::string::npos)
        << status.message() << "\nexpected: " << c.expected;
  }
}

TEST(Config, UnknownKeysNameKeyOriginAndSuggestion) {
  StatusOr<Config> config = Config::FromString(
      "example:\n"
      "  voxel_size: 0.01\n"
      "  voxle_size: 0.02\n"
      "tsdf:\n"
      "  something: 1\n",
      "default.yaml");
  ASSERT_TRUE(config.ok());
  ExampleOptions options;
  const Status status = LoadExample(&*config, &options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find(
                "unknown config key 'example.voxle_size' (default.yaml:3); "
                "did you mean 'example.voxel_size'?"),
            std::string::npos)
      << status.message();
  EXPECT_NE(
      status.message().find("unknown config key 'tsdf.something' (default."
                            "yaml:5)"),
      std::string::npos)
      << status.message();
  config->MarkConsumed("example.voxle_size");
  config->MarkConsumed("tsdf.something");
  EXPECT_TRUE(config->CheckAllConsumed().ok());
}

TEST(Config, SyntaxErrorsDuplicatesAndBadTopLevel) {
  StatusOr<Config> config =
      Config::FromString("a:\n  b: 1\n c: [\n", "bad.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.status().message().find("bad.yaml:"), std::string::npos);
  EXPECT_NE(config.status().message().find("YAML error"), std::string::npos);

  config = Config::FromString("a:\n  b: 1\na.b: 2\n", "dup.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.status().message().find(
                "dup.yaml:3: duplicate key 'a.b' (first at dup.yaml:2)"),
            std::string::npos)
      << config.status().message();

  config = Config::FromString("- 1\n- 2\n", "list.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.status().message().find("list.yaml: expected a map"),
            std::string::npos);
}

TEST(Config, OverridesApplyOnTopAsYamlScalars) {
  StatusOr<Config> config = Config::FromString(
      "example:\n  voxel_size: 0.01\n  name: base\n", "default.yaml");
  ASSERT_TRUE(config.ok());
  ASSERT_TRUE(config
                  ->ApplyOverrides(
                      {"example.voxel_size=0.004", "example.use_color=false",
                       "example.weights=[2, 3]", "example.name='with = sign'"})
                  .ok());
  ExampleOptions options;
  const Status status = LoadExample(&*config, &options);
  ASSERT_TRUE(status.ok()) << status.ToString();
  EXPECT_EQ(options.voxel_size, 0.004);
  EXPECT_FALSE(options.use_color);
  EXPECT_EQ(options.weights, (std::vector<double>{2, 3}));
  EXPECT_EQ(options.name, "with = sign");
  EXPECT_EQ(config->Origin("example.voxel_size"),
            "--set example.voxel_size=0.004");
}

TEST(Config, BadOverridesAreReported) {
  Config config;
  EXPECT_FALSE(config.ApplyOverride("example.voxel_size").ok());
  EXPECT_FALSE(config.ApplyOverride("=3").ok());
  ASSERT_TRUE(config.ApplyOverride("example.voxle_size=0.1").ok());
  ASSERT_TRUE(config.ApplyOverride("example.max_iterations=lots").ok());
  ExampleOptions options;
  Status status = LoadExample(&config, &options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "example.max_iterations: expected an integer, got 'lots' (--set "
            "example.max_iterations=lots)");
  ASSERT_TRUE(config.ApplyOverride("example.max_iterations=3").ok());
  Config fresh;
  ASSERT_TRUE(fresh.ApplyOverride("example.voxle_size=0.1").ok());
  status = LoadExample(&fresh, &options);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("unknown config key 'example.voxle_size' "
                                  "(--set example.voxle_size=0.1)"),
            std::string::npos)
      << status.message();
}

TEST(Config, LaterFilesReplaceEarlierKeys) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("base.yaml"), "example:\n  voxel_size: 0.01\n");
  WriteTextFile(dir.File("fine.yaml"), "example.voxel_size: 0.004\n");
  StatusOr<Config> config = Config::FromFile(dir.File("base.yaml"));
  ASSERT_TRUE(config.ok());
  ASSERT_TRUE(config->AddFile(dir.File("fine.yaml")).ok());
  double voxel_size = 0;
  ASSERT_TRUE(config->Get("example.voxel_size", &voxel_size).ok());
  EXPECT_EQ(voxel_size, 0.004);
  EXPECT_EQ(config->Origin("example.voxel_size"), dir.File("fine.yaml") + ":1");
  EXPECT_EQ(config->ToYaml(), "example.voxel_size: 0.004\n");
}

struct PositiveOptions {
  double voxel_size = 0.01;
  bool Validate(std::string* error) const {
    if (voxel_size > 0) return true;
    *error =
        "tsdf.voxel_size = " + std::to_string(voxel_size) + "; must be > 0";
    return false;
  }
};

TEST(Config, ValidateOptionsWrapsTheMessage) {
  PositiveOptions options;
  EXPECT_TRUE(ValidateOptions(options).ok());
  options.voxel_size = -1;
  const Status status = ValidateOptions(options);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("tsdf.voxel_size = -1"), std::string::npos);
}

}  // namespace
}  // namespace bundle
