// report.html of `bundlekit reconstruct` (beside report.json): summary,
// trajectory top and side views against ground truth, ATE per frame, RPE,
// time per stage, correspondences kept per filter stage (local chunks and
// global keyframes), solver convergence of the global and refinement
// solves, and views ray-cast from the TSDF (RenderReconstructionViews).
#ifndef APPS_RECONSTRUCT_REPORT_H_
#define APPS_RECONSTRUCT_REPORT_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "libbundle/bundling/bundler.h"
#include "libbundle/eval/html_report.h"
#include "libbundle/geometry/camera.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/tsdf/tsdf_volume.h"
#include "libbundle/util/status.h"

namespace bundle {

// Colour and shaded ray casts of `volume` from up to `num_views` valid frame
// poses spread over the sequence, at `camera` scaled to at most 320 pixels
// wide, as PNG bytes. Views that fail to render are left out.
std::vector<ReportImage> RenderReconstructionViews(
    const TsdfVolume& volume, const CameraIntrinsics& camera,
    const std::vector<FrameResult>& frames, int num_views, int num_threads);

// Writes the page atomically. `report` is the report.json object (its
// summary, times and evaluation fields are shown); `ground_truth` may be
// empty (no trajectory figures), `estimate` has one entry per frame.
Status WriteReconstructReport(const std::string& path,
                              const nlohmann::ordered_json& report,
                              const BundlingResult& result,
                              const Trajectory& ground_truth,
                              const Trajectory& estimate,
                              const std::vector<ReportImage>& views);

}  // namespace bundle

#endif  // APPS_RECONSTRUCT_REPORT_H_
