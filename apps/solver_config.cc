#include "apps/solver_config.h"

#include <filesystem>

#include "apps/pipeline_config.h"
#include "libbundle/io/config.h"
#include "libbundle/io/embedded_configs.h"
#include "libbundle/util/string_util.h"

namespace bundle {

StatusOr<SolverConfig> LoadSolverConfig(
    const std::string& path, const std::vector<std::string>& overrides) {
  SolverConfig result;
  Config config;
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) {
    BUNDLE_RETURN_IF_ERROR(config.AddFile(path));
    result.source = path;
  } else {
    const std::string embedded =
        StartsWith(path, "configs/") ? path.substr(8) : path;
    if (FindEmbeddedConfig(embedded) == nullptr) {
      std::string known;
      for (const std::string& name : ListEmbeddedConfigs("solvers")) {
        known += " " + name;
      }
      return NotFound(path +
                      ": no such file, and no embedded config of that "
                      "name; embedded solver configs:" +
                      known);
    }
    BUNDLE_RETURN_IF_ERROR(config.AddEmbedded(embedded));
    result.source = embedded + " (embedded)";
  }
  BUNDLE_RETURN_IF_ERROR(config.ApplyOverrides(overrides));
  result.name = std::filesystem::path(path).stem().string();
  const auto in_source = [&](const Status& status) {
    return status.ok()
               ? status
               : InvalidArgument(result.source + ": " + status.message());
  };
  const ConfigSection root = config.Section("");
  BUNDLE_RETURN_IF_ERROR(in_source(ReadSolverSection(root, &result.solver)));
  BUNDLE_RETURN_IF_ERROR(in_source(config.Get("compare.name", &result.name)));
  BUNDLE_RETURN_IF_ERROR(
      in_source(config.Get("compare.cost_tolerance", &result.cost_tolerance)));
  BUNDLE_RETURN_IF_ERROR(in_source(config.CheckAllConsumed()));
  if (result.name.empty()) {
    return InvalidArgument(result.source +
                           ": compare.name = ''; must not be empty");
  }
  std::string error;
  if (!result.Validate(&error)) {
    return InvalidArgument(result.source + ": " + error);
  }
  return result;
}

}  // namespace bundle
