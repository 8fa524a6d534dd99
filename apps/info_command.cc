// bundlekit info SEQUENCE: what a sequence holds and how it will be read.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/commands.h"
#include "apps/sequence_options.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

// Fixed-point, except for magnitudes where that would print hundreds of
// digits (a timestamp of 1e300): those in the shortest exact form.
std::string Fixed(double value, int decimals) {
  if (!(std::fabs(value) < 1e15)) return FormatDouble(value);
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << value;
  return out.str();
}

std::string Time(double t) {
  if (std::isinf(t)) return t < 0 ? "start" : "end";
  return Fixed(t, 6);
}

std::string CameraLine(const CameraIntrinsics& camera) {
  std::ostringstream out;
  out << camera.name << " (" << camera.width << "x" << camera.height << ", fx "
      << FormatDouble(camera.fx, 9) << ", fy " << FormatDouble(camera.fy, 9)
      << ", cx " << FormatDouble(camera.cx, 9) << ", cy "
      << FormatDouble(camera.cy, 9);
  if (camera.HasDistortion()) {
    out << ", k1 " << FormatDouble(camera.k1, 9) << " k2 "
        << FormatDouble(camera.k2, 9) << " p1 " << FormatDouble(camera.p1, 9)
        << " p2 " << FormatDouble(camera.p2, 9) << " k3 "
        << FormatDouble(camera.k3, 9);
  } else {
    out << ", no distortion";
  }
  out << ")";
  return out.str();
}

// Prints the report to `out`; returns the exit code (1 when frame 0 cannot be
// read, with the reason also on `err`: scripts read stderr, not the listing).
int PrintInfo(const SequenceReader& reader, std::ostream& out,
              std::ostream& err) {
  const SequenceInfo& info = reader.info();
  const int n = reader.NumFrames();
  out << "sequence:      " << info.path << "\n"
      << "format:        " << info.format << "\n"
      << "frames:        " << n << "\n";
  if (!info.association.empty()) {
    out << "pairing:       " << info.association << "; "
        << info.num_unpaired_color << " colour and " << info.num_unpaired_depth
        << " depth images unpaired";
    if (info.num_shared_depth > 0) {
      out << ", " << info.num_shared_depth
          << " colour frames share a depth image";
    }
    out << "\n";
  }
  int exit_code = 0;
  StatusOr<RgbdFrame> first = reader.ReadFrame(0);
  if (first.ok()) {
    out << "resolution:    " << first->color.cols << "x" << first->color.rows
        << " (frame 0)\n";
  } else {
    out << "resolution:    unknown: " << first.status().message() << "\n";
    err << "bundlekit info: cannot read frame 0: " << first.status().message()
        << "\n";
    exit_code = 1;
  }
  out << "camera:        " << CameraLine(info.camera) << "\n"
      << "  chosen:      " << info.camera_reason << "\n"
      << "depth scale:   " << FormatDouble(info.depth_scale)
      << " raw units per metre";
  if (info.depth_invalid_value >= 0) {
    out << " (" << info.depth_invalid_value << " = missing)";
  }
  out << "\n";
  const double t0 = reader.Frame(0).timestamp;
  const double t1 = reader.Frame(n - 1).timestamp;
  out << "time span:     " << Fixed(t0, 6) << " .. " << Fixed(t1, 6) << " ("
      << Fixed(t1 - t0, 3) << " s";
  if (n > 1 && t1 > t0) out << ", " << Fixed((n - 1) / (t1 - t0), 1) << " Hz";
  out << "; timestamps from " << info.timestamp_source << ")\n";
  if (info.groundtruth_path.empty()) {
    out << "ground truth:  none\n";
  } else {
    out << "ground truth:  " << info.groundtruth_path << " ("
        << info.num_gt_poses << " poses)\n"
        << "  coverage:    " << (info.num_gt_exact + info.num_gt_interpolated)
        << "/" << n << " frames: " << info.num_gt_exact << " exact, "
        << info.num_gt_interpolated << " interpolated, " << info.num_gt_missing
        << " none\n";
    if (info.gt_gaps.empty()) {
      out << "  gaps:        none\n";
    }
    for (const GtGap& gap : info.gt_gaps) {
      out << "  gap:         " << Time(gap.begin) << " .. " << Time(gap.end);
      if (std::isfinite(gap.begin) && std::isfinite(gap.end)) {
        out << " (" << Fixed(gap.end - gap.begin, 3) << " s)";
      }
      out << ": frames " << gap.first_frame;
      if (gap.last_frame != gap.first_frame) out << "-" << gap.last_frame;
      out << ", " << gap.num_interpolated << " interpolated, "
          << gap.num_missing << " without GT\n";
    }
  }
  for (const std::string& note : info.notes) {
    out << "note:          " << note << "\n";
  }
  return exit_code;
}

}  // namespace

void AddInfoCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "info",
      "Describe a sequence: format, frames, resolution, camera and why, "
      "depth scale, time span, ground-truth coverage and gaps");
  auto path = std::make_shared<std::string>();
  auto options = std::make_shared<SequenceOptions>();
  sub->add_option("sequence", *path,
                  "Sequence folder or .sens file (TUM, ICL-NUIM, 7-Scenes, "
                  "Redwood, ScanNet/BundleFusion .sens)")
      ->required();
  AddSequenceOptions(sub, options.get());
  sub->callback([path, options, exit_code] {
    StatusOr<std::unique_ptr<SequenceReader>> reader =
        OpenSequence(*path, *options);
    if (!reader.ok()) {
      *exit_code = ReportStatus("info", reader.status());
      return;
    }
    *exit_code = PrintInfo(**reader, std::cout, std::cerr);
  });
}

}  // namespace bundle
