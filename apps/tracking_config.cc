#include "apps/tracking_config.h"

#include "apps/option_fields.h"

namespace bundle {

Status ReadIcpConfig(const ConfigSection& section, IcpOptions* options) {
  return ReadFields(section.config(), section.prefix(), options);
}

Status ReadTrackingConfig(Config* config, TrackerOptions* options) {
  return ReadFields(config, "tracking", options);
}

}  // namespace bundle
