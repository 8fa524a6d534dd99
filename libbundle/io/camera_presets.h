// Camera presets (configs/cameras/*.yaml, embedded in the library) and camera
// YAML files.
//
// A camera file is a flat YAML map of the CameraIntrinsics fields:
//   width: 640      # pixels, required
//   height: 480     # pixels, required
//   fx: 517.3       # pixels, required (also fy, cx, cy)
//   k1: 0.26        # optional Brown-Conrady terms k1 k2 p1 p2 k3, default 0
// Unknown keys, missing required keys, non-numbers and values that fail
// CameraIntrinsics::Validate are errors naming the file, line and key.
#ifndef LIBBUNDLE_IO_CAMERA_PRESETS_H_
#define LIBBUNDLE_IO_CAMERA_PRESETS_H_

#include <string>
#include <vector>

#include "libbundle/geometry/camera.h"
#include "libbundle/util/status.h"

namespace bundle {

// Names of the embedded presets, sorted: 7scenes, icl_nuim,
// primesense_default, tum_fr1, tum_fr2, tum_fr3.
std::vector<std::string> CameraPresetNames();

// The embedded preset `name`; InvalidArgument listing the valid names when
// there is none. The result's `name` is the preset name.
StatusOr<CameraIntrinsics> CameraPreset(const std::string& name);

// True when LoadCamera reads `preset_or_path` as a path (rule below).
bool IsCameraPath(const std::string& preset_or_path);

// A preset name or a path to a camera YAML file. An argument that names an
// existing file, contains '/' or ends in .yaml/.yml is a path; anything else
// must be a preset. Errors: InvalidArgument for an unknown preset or a bad
// file (message "path:line: ..."), NotFound for a missing file. The result's
// `name` is the preset name or the path.
StatusOr<CameraIntrinsics> LoadCamera(const std::string& preset_or_path);

// Parses camera YAML text; `source` (a path or "preset tum_fr1") prefixes
// the error messages.
StatusOr<CameraIntrinsics> ParseCameraYaml(const std::string& text,
                                           const std::string& source);

// The YAML text ParseCameraYaml reads back to the same intrinsics.
std::string CameraToYaml(const CameraIntrinsics& camera);

}  // namespace bundle

#endif  // LIBBUNDLE_IO_CAMERA_PRESETS_H_
