// bundlekit config: the options a run uses, from the one field list of
// apps/option_fields.h.
//   config --dump-defaults        configs/default.yaml as the defaults
//                                 generate it
//                                 (scripts/update_default_config.sh)
//   config --dump [--config F] [--set k=v]...
//                                 the effective config of a run, every key
//   config --explain KEY [--config F] [--set k=v]...
//                                 a key's value, allowed values and doc; for
//                                 a section, every key under it
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/pipeline_config.h"

namespace bundle {
namespace {

struct ConfigArgs {
  bool dump_defaults = false;
  bool dump = false;
  std::string explain;
  std::string config;
  std::vector<std::string> sets;
};

Status RunConfig(const ConfigArgs& args) {
  const int modes = (args.dump_defaults ? 1 : 0) + (args.dump ? 1 : 0) +
                    (args.explain.empty() ? 0 : 1);
  if (modes != 1) {
    return InvalidArgument(
        "give exactly one of --dump-defaults, --dump, --explain KEY");
  }
  if (args.dump_defaults) {
    std::cout << DefaultConfigYaml();
    return Status::Ok();
  }
  StatusOr<CommandConfig> config = LoadCommandConfig(args.config, args.sets);
  if (!config.ok()) return config.status();
  if (args.dump) {
    std::cout << config->effective_yaml;
    return Status::Ok();
  }
  StatusOr<std::string> text =
      ExplainKey(args.explain, config->pipeline, config->tracking);
  if (!text.ok()) return InvalidArgument(text.status().message());
  std::cout << *text;
  return Status::Ok();
}

}  // namespace

void AddConfigCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "config", "Print the default or effective config, or explain a key");
  auto args = std::make_shared<ConfigArgs>();
  sub->add_flag("--dump-defaults", args->dump_defaults,
                "Print configs/default.yaml as the options' defaults "
                "generate it");
  sub->add_flag("--dump", args->dump,
                "Print the effective config (default.yaml, --config, --set)");
  sub->add_option("--explain", args->explain,
                  "Describe KEY (value, allowed values, doc) or every key "
                  "of a section");
  sub->add_option("--config", args->config,
                  "YAML layered over the embedded default.yaml")
      ->check(ReadableFile());
  sub->add_option("--set", args->sets, "Override key=value (repeatable)");
  sub->callback([args, exit_code] {
    *exit_code = ReportStatus("config", RunConfig(*args));
  });
}

}  // namespace bundle
