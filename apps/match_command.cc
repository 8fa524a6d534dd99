// bundlekit match SEQUENCE --pairs SPEC --out DIR: run the sparse front end
// on chosen frame pairs and write what every stage did, to tune the
// thresholds for a new sensor.
//
//   --pairs I,J             one pair
//   --pairs chunk:START,END every pair within frames START..END (inclusive)
//   --pairs all-to:K        frame K against every earlier frame 0..K-1
//
// Per pair (I < J as given) DIR/pair_I_J/ holds:
//   correspondences.csv  accepted correspondences: frame, keypoint, pixel and
//                        3-D point (metres, that frame's camera) in each
//                        frame, descriptor distance;
//   pair.json            counts after each stage, verdict and reason, the
//                        Kabsch cam_i_from_cam_j, filter statistics, the
//                        median epipolar (Sampson) distance of the accepted
//                        keypoints' pixels under it, whether each frame's
//                        depth was moved to its colour time, and the error
//                        against ground truth when the sequence has it;
//   matches.png          the two undistorted images side by side, accepted
//                        matches green, rejected red.
// DIR/summary.csv has one line per pair. Every file is written atomically.
//
// As in the bundler, each frame's depth is first moved to its colour time
// (frames.depth_timing; the motion comes from the next frame of the sequence,
// or the previous one for the last frame: CompensateDepthTimeFromNeighbor).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/commands.h"
#include "apps/front_end_config.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "libbundle/correspondences/front_end.h"
#include "libbundle/io/config.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/file_util.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

struct MatchArgs {
  std::string sequence;
  std::string pairs;
  std::string out;
  std::string config;
  std::vector<std::string> overrides;
  int threads = 0;
  bool strict = false;  // a bad frame fails the run (default: skip its pairs)
  SequenceOptions sequence_options;
};

bool ParseIndex(const std::string& text, int* value) {
  long long v = 0;
  if (!ParseInt(Trim(text), &v) || v < 0 || v > (1 << 30)) return false;
  *value = static_cast<int>(v);
  return true;
}

// Frame pairs of a --pairs spec, checked against the sequence length.
StatusOr<std::vector<FramePair>> ParsePairs(const std::string& spec,
                                            int num_frames) {
  const std::string usage =
      "--pairs '" + spec + "'; must be I,J | chunk:START,END | all-to:K";
  std::string kind;
  std::string rest = spec;
  const size_t colon = spec.find(':');
  if (colon != std::string::npos) {
    kind = spec.substr(0, colon);
    rest = spec.substr(colon + 1);
  }
  std::vector<FramePair> pairs;
  int last = -1;
  if (kind.empty() || kind == "chunk") {
    const std::vector<std::string> parts = Split(rest, ',');
    int a = 0;
    int b = 0;
    if (parts.size() != 2 || !ParseIndex(parts[0], &a) ||
        !ParseIndex(parts[1], &b) || a == b) {
      return InvalidArgument(usage + " with two different frame indices");
    }
    if (kind.empty()) {
      pairs.emplace_back(std::min(a, b), std::max(a, b));
    } else {
      if (b < a) return InvalidArgument(usage + " with START < END");
      pairs = ChunkPairs(a, b);
    }
    last = std::max(a, b);
  } else if (kind == "all-to") {
    int k = 0;
    if (!ParseIndex(rest, &k) || k == 0) {
      return InvalidArgument(usage + " with K >= 1");
    }
    std::vector<int> earlier;
    for (int e = 0; e < k; ++e) earlier.push_back(e);
    pairs = PairsToEarlier(k, earlier);
    last = k;
  } else {
    return InvalidArgument(usage);
  }
  if (last >= num_frames) {
    return InvalidArgument("--pairs '" + spec + "': frame " +
                           std::to_string(last) + " is past the last frame " +
                           std::to_string(num_frames - 1));
  }
  return pairs;
}

// Front-end options: LoadCommandConfig (default.yaml, --config, --set), the
// whole config read and checked as every command does (unknown keys and bad
// values anywhere are errors, exit 2); match uses the front end.
Status LoadOptions(const MatchArgs& args, FrontEndOptions* options) {
  StatusOr<CommandConfig> config =
      LoadCommandConfig(args.config, args.overrides);
  if (!config.ok()) return config.status();
  *options = config->pipeline.bundling.front_end;
  options->frames.num_threads = 1;  // frames are processed in parallel
  return ValidateOptions(*options);
}

std::string Num(double value) { return FormatDouble(value, 9); }

nlohmann::json PoseJson(const Pose3d& pose) {
  double p[7];
  pose.ToParameters(p);
  nlohmann::json matrix = nlohmann::json::array();
  const Matrix4d m = pose.ToMatrix();
  for (int r = 0; r < 4; ++r) {
    matrix.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  }
  return {{"qx_qy_qz_qw", {p[0], p[1], p[2], p[3]}},
          {"t", {p[4], p[5], p[6]}},
          {"matrix", matrix}};
}

// A frame's depth/colour time offset and whether its depth was moved to the
// colour time.
struct DepthTime {
  double offset_s = 0.0;  // depth minus colour timestamp, seconds
  bool moved = false;
};

nlohmann::json PairJson(const PairCorrespondences& pair, const Frame& fi,
                        const Frame& fj, const DepthTime& time_i,
                        const DepthTime& time_j) {
  nlohmann::json j;
  j["frame_i"] = pair.frame_i;
  j["frame_j"] = pair.frame_j;
  j["keypoints_i"] = fi.keypoints.size();
  j["keypoints_j"] = fj.keypoints.size();
  j["accepted"] = pair.accepted;
  j["stage"] = FilterStageName(pair.stage);
  j["reason"] = pair.reason;
  j["depth_offset_s"] = {time_i.offset_s, time_j.offset_s};
  j["depth_moved_to_color_time"] = {time_i.moved, time_j.moved};
  j["counts"] = {{"raw", pair.counts.raw},
                 {"kabsch", pair.counts.kabsch},
                 {"degenerate", pair.counts.degenerate},
                 {"surface_area", pair.counts.surface_area},
                 {"dense_verify", pair.counts.dense_verify}};
  if (pair.counts.kabsch > 0) {
    j["cam_i_from_cam_j"] = PoseJson(pair.cam_i_from_cam_j);
    j["kabsch"] = {{"max_residual_m", pair.max_residual},
                   {"ransac_iterations", pair.ransac_iterations}};
    j["condition_ratio"] = {pair.condition_i, pair.condition_j};
    j["surface_area_m2"] = {pair.surface_area_i, pair.surface_area_j};
    j["dense"] = {{"num_valid", pair.dense.num_valid},
                  {"num_consistent", pair.dense.num_consistent},
                  {"valid_fraction", pair.dense.valid_fraction},
                  {"rms_distance_m", pair.dense.rms_distance}};
  }
  // NaN (rejected, or no translation) is written as null.
  j["epipolar_median_px"] = pair.epipolar_error;
  if (fi.world_from_cam_gt && fj.world_from_cam_gt) {
    const Pose3d gt = fi.world_from_cam_gt->Inverse() * *fj.world_from_cam_gt;
    nlohmann::json g;
    g["cam_i_from_cam_j"] = PoseJson(gt);
    if (pair.counts.kabsch > 0) {
      const Pose3d error = gt.Inverse() * pair.cam_i_from_cam_j;
      g["kabsch_translation_error_m"] = error.translation().norm();
      g["kabsch_rotation_error_deg"] = RotationAngle(error) * 180.0 / M_PI;
    }
    int within = 0;
    for (const Correspondence& c : pair.correspondences) {
      if ((gt * c.point_in_cam_j - c.point_in_cam_i).norm() < 0.03) ++within;
    }
    g["accepted_within_3cm"] = within;
    // The same depth-free figure under the reference pose: where the Kabsch
    // pose and the ground truth disagree, the pixels say which fits better.
    g["epipolar_median_px"] =
        MedianSampsonDistance(fi, fj, pair.correspondences, gt);
    j["ground_truth"] = g;
  }
  return j;
}

std::string CorrespondencesCsv(const PairCorrespondences& pair, const Frame& fi,
                               const Frame& fj) {
  std::ostringstream out;
  out << "frame_i,keypoint_i,u_i,v_i,x_i,y_i,z_i,frame_j,keypoint_j,u_j,v_j,"
         "x_j,y_j,z_j,descriptor_distance\n";
  for (const Correspondence& c : pair.correspondences) {
    const Keypoint& ki = fi.keypoints[c.keypoint_i];
    const Keypoint& kj = fj.keypoints[c.keypoint_j];
    out << pair.frame_i << "," << c.keypoint_i << "," << Num(ki.pixel.x())
        << "," << Num(ki.pixel.y()) << "," << Num(c.point_in_cam_i.x()) << ","
        << Num(c.point_in_cam_i.y()) << "," << Num(c.point_in_cam_i.z()) << ","
        << pair.frame_j << "," << c.keypoint_j << "," << Num(kj.pixel.x())
        << "," << Num(kj.pixel.y()) << "," << Num(c.point_in_cam_j.x()) << ","
        << Num(c.point_in_cam_j.y()) << "," << Num(c.point_in_cam_j.z()) << ","
        << Num(c.descriptor_distance) << "\n";
  }
  return out.str();
}

// The colour image as the front end saw it (undistorted when it was).
StatusOr<cv::Mat> DisplayImage(const SequenceReader& reader, int index,
                               const FrameOptions& options) {
  StatusOr<RgbdFrame> rgbd = reader.ReadFrame(index);
  if (!rgbd.ok()) return rgbd.status();
  const CameraIntrinsics& camera = reader.info().camera;
  if (!options.undistort || !camera.HasDistortion()) return rgbd->color;
  cv::Mat map_x;
  cv::Mat map_y;
  camera.UndistortionMaps(&map_x, &map_y);
  cv::Mat undistorted;
  cv::remap(rgbd->color, undistorted, map_x, map_y, cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return undistorted;
}

cv::Mat DrawMatches(const cv::Mat& image_i, const cv::Mat& image_j,
                    const PairCorrespondences& pair, const Frame& fi,
                    const Frame& fj) {
  cv::Mat canvas(std::max(image_i.rows, image_j.rows),
                 image_i.cols + image_j.cols, CV_8UC3, cv::Scalar::all(0));
  image_i.copyTo(canvas(cv::Rect(0, 0, image_i.cols, image_i.rows)));
  image_j.copyTo(canvas(cv::Rect(image_i.cols, 0, image_j.cols, image_j.rows)));
  // Rejected first, so accepted lines are drawn on top.
  for (const bool accepted : {false, true}) {
    const cv::Scalar color =
        accepted ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255);
    for (size_t k = 0; k < pair.raw_matches.size(); ++k) {
      if (pair.raw_accepted[k] != accepted) continue;
      const Keypoint& ki = fi.keypoints[pair.raw_matches[k].index_i];
      const Keypoint& kj = fj.keypoints[pair.raw_matches[k].index_j];
      const cv::Point2f a(ki.pixel.x(), ki.pixel.y());
      const cv::Point2f b(kj.pixel.x() + image_i.cols, kj.pixel.y());
      cv::line(canvas, a, b, color, 1, cv::LINE_AA);
      cv::circle(canvas, a, 3, color, 1, cv::LINE_AA);
      cv::circle(canvas, b, 3, color, 1, cv::LINE_AA);
    }
  }
  return canvas;
}

Status RunMatch(const MatchArgs& args) {
  FrontEndOptions options;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options));
  StatusOr<std::unique_ptr<SequenceReader>> opened =
      OpenSequence(args.sequence, args.sequence_options);
  if (!opened.ok()) return opened.status();
  const SequenceReader& reader = **opened;
  if (reader.NumFrames() == 0) {
    return DataError(args.sequence + ": the sequence has no frames");
  }
  StatusOr<std::vector<FramePair>> pairs =
      ParsePairs(args.pairs, reader.NumFrames());
  if (!pairs.ok()) return pairs.status();

  // Each frame the pairs need, and the neighbour that gives its motion over
  // the depth/colour offset, processed once (in parallel).
  std::set<int> needed;
  for (const FramePair& p : *pairs) {
    needed.insert(p.first);
    needed.insert(p.second);
  }
  const int num_frames = reader.NumFrames();
  auto neighbor_of = [num_frames](int id) {
    return id + 1 < num_frames ? id + 1 : id - 1;
  };
  const bool compensate = options.frames.depth_timing.compensate;
  std::set<int> to_read = needed;
  if (compensate) {
    for (const int id : needed) {
      if (neighbor_of(id) >= 0) to_read.insert(neighbor_of(id));
    }
  }
  const std::vector<int> ids(to_read.begin(), to_read.end());
  std::map<int, int> slot_of;
  for (size_t k = 0; k < ids.size(); ++k) slot_of[ids[k]] = k;
  std::vector<Frame> raw(ids.size());
  std::vector<Status> statuses(ids.size());
  Progress progress("match: frames", static_cast<int64_t>(ids.size()));
  // Batches, so the progress line (not thread-safe) advances from here.
  const int64_t batch = 2 * ResolveNumThreads(args.threads);
  for (int64_t begin = 0; begin < static_cast<int64_t>(ids.size());
       begin += batch) {
    const int64_t end =
        std::min<int64_t>(begin + batch, static_cast<int64_t>(ids.size()));
    ParallelFor(begin, end, args.threads, [&](int64_t k) {
      StatusOr<RgbdFrame> rgbd = reader.ReadFrame(ids[k]);
      if (!rgbd.ok()) {
        statuses[k] = rgbd.status();
        return;
      }
      StatusOr<Frame> frame = MakeFrame(*rgbd, reader.info().camera,
                                        options.frames, options.features);
      if (!frame.ok()) {
        statuses[k] = frame.status();
      } else {
        raw[k] = std::move(frame).value();
      }
    });
    progress.Advance(end - begin);
  }
  progress.Finish();
  // Bad frames (unreadable or unusable images): their pairs are skipped and
  // reported; --strict stops.
  std::map<int, std::string> bad_frames;
  for (size_t k = 0; k < ids.size(); ++k) {
    const Status& status = statuses[k];
    if (status.ok()) continue;
    if (status.code() == StatusCode::kCancelled || args.strict) {
      return Status(
          status.code(),
          status.message() + (args.strict ? " (--strict stops at the first bad "
                                            "frame; nothing was written)"
                                          : ""));
    }
    bad_frames[ids[k]] = status.message();
    std::cerr << "bundlekit match: "
              << InvalidFrameLine(ids[k], status.message()) << "\n";
    statuses[k] = Status::Ok();
  }
  // Depth moved to the colour time (the raw neighbour gives the motion).
  std::vector<Frame> frames = raw;
  std::vector<DepthTime> times(ids.size());
  ParallelFor(
      0, static_cast<int64_t>(ids.size()), args.threads, [&](int64_t k) {
        times[k].offset_s = raw[k].depth_timestamp - raw[k].timestamp;
        const int neighbor = neighbor_of(ids[k]);
        if (!compensate || needed.count(ids[k]) == 0 || neighbor < 0 ||
            bad_frames.count(ids[k]) > 0 || bad_frames.count(neighbor) > 0) {
          return;
        }
        StatusOr<bool> moved = CompensateDepthTimeFromNeighbor(
            raw[slot_of.at(neighbor)], options, &frames[k]);
        if (!moved.ok()) {
          statuses[k] = moved.status();
        } else {
          times[k].moved = *moved;
        }
      });
  for (const Status& status : statuses) BUNDLE_RETURN_IF_ERROR(status);

  std::vector<FramePair> slot_pairs;
  std::vector<std::string> skipped;  // summary.csv lines of skipped pairs
  for (const FramePair& p : *pairs) {
    const auto bad = bad_frames.count(p.first) > 0 ? bad_frames.find(p.first)
                                                   : bad_frames.find(p.second);
    if (bad != bad_frames.end()) {
      std::string reason = InvalidFrameLine(bad->first, bad->second);
      std::cout << "pair " << p.first << "-" << p.second << ": skipped ("
                << reason << ")\n";
      std::replace(reason.begin(), reason.end(), ',', ';');
      skipped.push_back(std::to_string(p.first) + "," +
                        std::to_string(p.second) +
                        ",0,0,0,0,0,0,0,0,bad_frame," + reason + "\n");
      continue;
    }
    slot_pairs.emplace_back(slot_of[p.first], slot_of[p.second]);
  }
  if (slot_pairs.empty()) {
    return DataError("no pair could be matched: every pair has a bad frame (" +
                     bad_frames.begin()->second + "); nothing was written");
  }
  StatusOr<std::vector<PairCorrespondences>> results =
      MatchFramePairs(frames, slot_pairs, options, args.threads);
  if (!results.ok()) return results.status();

  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
  std::ostringstream summary;
  summary << "frame_i,frame_j,keypoints_i,keypoints_j,raw,kabsch,degenerate,"
             "surface_area,dense_verify,accepted,stage,reason\n";
  int num_accepted = 0;
  for (size_t k = 0; k < results->size(); ++k) {
    const PairCorrespondences& pair = (*results)[k];
    const Frame& fi = frames[slot_pairs[k].first];
    const Frame& fj = frames[slot_pairs[k].second];
    const std::string dir =
        JoinPath(args.out, "pair_" + std::to_string(pair.frame_i) + "_" +
                               std::to_string(pair.frame_j));
    const NewFolders pair_folder({dir});
    const Status written = [&]() -> Status {
      BUNDLE_RETURN_IF_ERROR(CreateDirectories(dir));
      BUNDLE_RETURN_IF_ERROR(
          WriteFileAtomically(JoinPath(dir, "correspondences.csv"),
                              CorrespondencesCsv(pair, fi, fj)));
      BUNDLE_RETURN_IF_ERROR(
          WriteFileAtomically(JoinPath(dir, "pair.json"),
                              PairJson(pair, fi, fj, times[slot_pairs[k].first],
                                       times[slot_pairs[k].second])
                                      .dump(2) +
                                  "\n"));
      StatusOr<cv::Mat> image_i =
          DisplayImage(reader, pair.frame_i, options.frames);
      if (!image_i.ok()) return image_i.status();
      StatusOr<cv::Mat> image_j =
          DisplayImage(reader, pair.frame_j, options.frames);
      if (!image_j.ok()) return image_j.status();
      std::vector<uchar> png;
      if (!cv::imencode(".png", DrawMatches(*image_i, *image_j, pair, fi, fj),
                        png)) {
        return IoError(JoinPath(dir, "matches.png") + ": PNG encoding failed");
      }
      BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
          JoinPath(dir, "matches.png"), std::string(png.begin(), png.end())));
      return Status::Ok();
    }();
    if (!written.ok()) {
      pair_folder.Remove();
      return written;
    }
    if (pair.accepted) ++num_accepted;
    std::string reason = pair.reason;
    std::replace(reason.begin(), reason.end(), ',', ';');
    summary << pair.frame_i << "," << pair.frame_j << "," << fi.keypoints.size()
            << "," << fj.keypoints.size() << "," << pair.counts.raw << ","
            << pair.counts.kabsch << "," << pair.counts.degenerate << ","
            << pair.counts.surface_area << "," << pair.counts.dense_verify
            << "," << (pair.accepted ? 1 : 0) << ","
            << FilterStageName(pair.stage) << "," << reason << "\n";
    std::cout << "pair " << pair.frame_i << "-" << pair.frame_j << ": "
              << (pair.accepted
                      ? "accepted, " +
                            std::to_string(pair.correspondences.size()) +
                            " correspondences"
                      : std::string("rejected at ") +
                            FilterStageName(pair.stage) + " (" + pair.reason +
                            ")")
              << "\n";
  }
  for (const std::string& line : skipped) summary << line;
  BUNDLE_RETURN_IF_ERROR(
      WriteFileAtomically(JoinPath(args.out, "summary.csv"), summary.str()));
  std::cout << num_accepted << " of " << results->size() + skipped.size()
            << " pairs accepted";
  if (!skipped.empty()) {
    std::cout << " (" << skipped.size() << " skipped for bad frames)";
  }
  std::cout << "; results in " << args.out << "\n";
  return Status::Ok();
}

}  // namespace

void AddMatchCommand(CLI::App* app, int* exit_code) {
  CLI::App* sub = app->add_subcommand(
      "match",
      "Run the sparse front end (SIFT/ORB, FLANN, BundleFusion's filters) on "
      "frame pairs and write correspondences, stage counts, the Kabsch pose "
      "and match images per pair");
  auto args = std::make_shared<MatchArgs>();
  sub->add_option("sequence", args->sequence, "Sequence folder or .sens file")
      ->required();
  sub->add_option("--pairs", args->pairs,
                  "I,J | chunk:START,END (all pairs within) | all-to:K (K "
                  "against every earlier frame)")
      ->required();
  sub->add_option("--out", args->out, "Output folder")
      ->check(OutputFolder())
      ->required();
  sub->add_option("--config", args->config,
                  "YAML config; its frames/features/matching/filters "
                  "sections are used")
      ->check(ReadableFile());
  sub->add_option(
      "--set", args->overrides,
      "Override a config key, e.g. --set filters.min_surface_area=0.02");
  AddThreadsOption(sub, &args->threads, "Threads (0 = all)");
  sub->add_flag("--strict", args->strict,
                "Fail the run on a bad frame (unreadable or unusable images) "
                "instead of skipping its pairs and reporting it");
  AddSequenceOptions(sub, &args->sequence_options);
  sub->callback([args, exit_code] {
    *exit_code = ReportStatus("match", RunMatch(*args));
  });
}

}  // namespace bundle
