#include "apps/front_end_config.h"

#include "apps/option_fields.h"

namespace bundle {

Status ReadFrontEndConfig(Config* config, FrontEndOptions* options) {
  BUNDLE_RETURN_IF_ERROR(ReadFields(config, "frames", &options->frames));
  BUNDLE_RETURN_IF_ERROR(ReadFields(config, "features", &options->features));
  BUNDLE_RETURN_IF_ERROR(ReadFields(config, "matching", &options->matching));
  return ReadFields(config, "filters", &options->filters);
}

}  // namespace bundle
