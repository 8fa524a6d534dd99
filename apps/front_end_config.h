// Config -> FrontEndOptions: the front end's sections of configs/default.yaml
// (frames:, features:, matching:, filters:), read through their field lists
// (apps/option_fields.h). Keys map one-to-one to the options fields
// (STYLE.md), e.g. filters.kabsch_max_residual <->
// FilterOptions::kabsch_max_residual, frames.depth.min_depth <->
// FrameOptions::depth.min_depth. Absent keys keep the in-class defaults
// (BundleFusion's values). frames.num_threads is not a config key: the
// command's thread count sets it.
#ifndef APPS_FRONT_END_CONFIG_H_
#define APPS_FRONT_END_CONFIG_H_

#include "libbundle/correspondences/front_end.h"
#include "libbundle/io/config.h"
#include "libbundle/util/status.h"

namespace bundle {

// Reads every front-end key present in `config` into *options. Type errors
// and bad enum names (features.type: sift|orb, matching.hamming_index:
// lsh|linear) are InvalidArgument naming the key and its origin; values are
// not validated here (call options->Validate). Unknown keys are left for
// Config::CheckAllConsumed.
Status ReadFrontEndConfig(Config* config, FrontEndOptions* options);

}  // namespace bundle

#endif  // APPS_FRONT_END_CONFIG_H_
