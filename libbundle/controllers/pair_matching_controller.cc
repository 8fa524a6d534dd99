#include "libbundle/controllers/pair_matching_controller.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "libbundle/io/invalid_frame.h"
#include "libbundle/util/parallel_for.h"
#include "libbundle/util/progress.h"
#include "libbundle/util/string_util.h"

namespace bundle {
namespace {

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

// The frame whose motion over the depth/colour offset compensates frame
// `id`: the next one, or the previous one for the last frame (-1: none).
int NeighborOf(int id, int num_frames) {
  return id + 1 < num_frames ? id + 1 : id - 1;
}

// A reason for a CSV field (no commas).
std::string CsvReason(std::string reason) {
  std::replace(reason.begin(), reason.end(), ',', ';');
  return reason;
}

}  // namespace

int PairMatchingResult::NumAccepted() const {
  int accepted = 0;
  for (const PairCorrespondences& pair : pairs) accepted += pair.accepted;
  return accepted;
}

nlohmann::json PairMatchingResult::PairJson(int k) const {
  const PairCorrespondences& pair = pairs[k];
  const Frame& fi = FrameOf(pair.frame_i);
  const Frame& fj = FrameOf(pair.frame_j);
  const DepthTime& time_i = times[slot_of.at(pair.frame_i)];
  const DepthTime& time_j = times[slot_of.at(pair.frame_j)];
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

std::string PairMatchingResult::CorrespondencesCsv(int k) const {
  const PairCorrespondences& pair = pairs[k];
  const Frame& fi = FrameOf(pair.frame_i);
  const Frame& fj = FrameOf(pair.frame_j);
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

std::string PairMatchingResult::SummaryCsv() const {
  std::ostringstream summary;
  summary << "frame_i,frame_j,keypoints_i,keypoints_j,raw,kabsch,degenerate,"
             "surface_area,dense_verify,accepted,stage,reason\n";
  for (const PairCorrespondences& pair : pairs) {
    summary << pair.frame_i << "," << pair.frame_j << ","
            << FrameOf(pair.frame_i).keypoints.size() << ","
            << FrameOf(pair.frame_j).keypoints.size() << "," << pair.counts.raw
            << "," << pair.counts.kabsch << "," << pair.counts.degenerate << ","
            << pair.counts.surface_area << "," << pair.counts.dense_verify
            << "," << (pair.accepted ? 1 : 0) << ","
            << FilterStageName(pair.stage) << "," << CsvReason(pair.reason)
            << "\n";
  }
  for (const SkippedPair& p : skipped) {
    summary << p.frame_i << "," << p.frame_j << ",0,0,0,0,0,0,0,0,bad_frame,"
            << CsvReason(p.reason) << "\n";
  }
  return summary.str();
}

std::string PairMatchingResult::PairLine(int k) const {
  const PairCorrespondences& pair = pairs[k];
  return "pair " + std::to_string(pair.frame_i) + "-" +
         std::to_string(pair.frame_j) + ": " +
         (pair.accepted
              ? "accepted, " + std::to_string(pair.correspondences.size()) +
                    " correspondences"
              : std::string("rejected at ") + FilterStageName(pair.stage) +
                    " (" + pair.reason + ")");
}

StatusOr<std::string> MatchImagePng(const PairMatchingResult& result, int k,
                                    const SequenceReader& reader,
                                    const FrameOptions& options) {
  const PairCorrespondences& pair = result.pairs[k];
  StatusOr<cv::Mat> image_i = DisplayImage(reader, pair.frame_i, options);
  if (!image_i.ok()) return image_i.status();
  StatusOr<cv::Mat> image_j = DisplayImage(reader, pair.frame_j, options);
  if (!image_j.ok()) return image_j.status();
  std::vector<uchar> png;
  if (!cv::imencode(
          ".png",
          DrawMatches(*image_i, *image_j, pair, result.FrameOf(pair.frame_i),
                      result.FrameOf(pair.frame_j)),
          png)) {
    return IoError("matches.png of pair " + std::to_string(pair.frame_i) + "-" +
                   std::to_string(pair.frame_j) + ": PNG encoding failed");
  }
  return std::string(png.begin(), png.end());
}

void PairMatchingController::ReadFrames(const SequenceReader& reader,
                                        PairMatchingResult* result,
                                        std::vector<Status>* statuses) const {
  const std::vector<int>& ids = result->frame_ids;
  result->frames.assign(ids.size(), Frame());
  statuses->assign(ids.size(), Status::Ok());
  Progress progress("match: frames", static_cast<int64_t>(ids.size()),
                    options_.show_progress);
  // Batches, so the progress line (not thread-safe) advances from here.
  const int64_t batch = 2 * ResolveNumThreads(options_.num_threads);
  for (int64_t begin = 0; begin < static_cast<int64_t>(ids.size());
       begin += batch) {
    const int64_t end =
        std::min<int64_t>(begin + batch, static_cast<int64_t>(ids.size()));
    ParallelFor(begin, end, options_.num_threads, [&](int64_t k) {
      StatusOr<RgbdFrame> rgbd = reader.ReadFrame(ids[k]);
      if (!rgbd.ok()) {
        (*statuses)[k] = rgbd.status();
        return;
      }
      StatusOr<Frame> frame =
          MakeFrame(*rgbd, reader.info().camera, options_.front_end.frames,
                    options_.front_end.features);
      if (!frame.ok()) {
        (*statuses)[k] = frame.status();
      } else {
        result->frames[k] = std::move(frame).value();
      }
    });
    progress.Advance(end - begin);
  }
  progress.Finish();
}

Status PairMatchingController::CompensateDepthTimes(
    const std::vector<Frame>& raw, const std::vector<bool>& needed,
    const std::map<int, std::string>& bad_frames, int num_frames,
    PairMatchingResult* result) const {
  const std::vector<int>& ids = result->frame_ids;
  const bool compensate = options_.front_end.frames.depth_timing.compensate;
  result->times.assign(ids.size(), DepthTime());
  std::vector<Status> statuses(ids.size());
  ParallelFor(0, static_cast<int64_t>(ids.size()), options_.num_threads,
              [&](int64_t k) {
                DepthTime& time = result->times[k];
                time.offset_s = raw[k].depth_timestamp - raw[k].timestamp;
                const int neighbor = NeighborOf(ids[k], num_frames);
                if (!compensate || !needed[k] || neighbor < 0 ||
                    bad_frames.count(ids[k]) > 0 ||
                    bad_frames.count(neighbor) > 0) {
                  return;
                }
                StatusOr<bool> moved = CompensateDepthTimeFromNeighbor(
                    raw[result->slot_of.at(neighbor)], options_.front_end,
                    &result->frames[k]);
                if (!moved.ok()) {
                  statuses[k] = moved.status();
                } else {
                  time.moved = *moved;
                }
              });
  for (const Status& status : statuses) BUNDLE_RETURN_IF_ERROR(status);
  return Status::Ok();
}

StatusOr<PairMatchingResult> PairMatchingController::Run(
    const SequenceReader& reader, const std::vector<FramePair>& pairs,
    PairMatchingObserver* observer) const {
  PairMatchingObserver quiet;
  if (observer == nullptr) observer = &quiet;
  // Each frame the pairs need, and the neighbour that gives its motion over
  // the depth/colour offset, processed once (in parallel).
  std::set<int> needed;
  for (const FramePair& p : pairs) {
    needed.insert(p.first);
    needed.insert(p.second);
  }
  const int num_frames = reader.NumFrames();
  std::set<int> to_read = needed;
  if (options_.front_end.frames.depth_timing.compensate) {
    for (const int id : needed) {
      if (NeighborOf(id, num_frames) >= 0) {
        to_read.insert(NeighborOf(id, num_frames));
      }
    }
  }
  PairMatchingResult result;
  result.frame_ids.assign(to_read.begin(), to_read.end());
  const std::vector<int>& ids = result.frame_ids;
  std::vector<bool> is_needed(ids.size());
  for (size_t k = 0; k < ids.size(); ++k) {
    result.slot_of[ids[k]] = k;
    is_needed[k] = needed.count(ids[k]) > 0;
  }
  std::vector<Status> statuses;
  ReadFrames(reader, &result, &statuses);
  // Bad frames (unreadable or unusable images): their pairs are skipped and
  // reported; strict stops.
  std::map<int, std::string> bad_frames;
  for (size_t k = 0; k < ids.size(); ++k) {
    const Status& status = statuses[k];
    if (status.ok()) continue;
    if (status.code() == StatusCode::kCancelled || options_.strict) {
      return Status(status.code(),
                    status.message() +
                        (options_.strict ? " (--strict stops at the first bad "
                                           "frame; nothing was written)"
                                         : ""));
    }
    bad_frames[ids[k]] = status.message();
    observer->OnBadFrame(ids[k], status.message());
  }
  // Depth moved to the colour time (the raw neighbour gives the motion).
  const std::vector<Frame> raw = result.frames;
  BUNDLE_RETURN_IF_ERROR(
      CompensateDepthTimes(raw, is_needed, bad_frames, num_frames, &result));

  std::vector<FramePair> slot_pairs;
  for (const FramePair& p : pairs) {
    const auto bad = bad_frames.count(p.first) > 0 ? bad_frames.find(p.first)
                                                   : bad_frames.find(p.second);
    if (bad != bad_frames.end()) {
      result.skipped.push_back(
          {p.first, p.second, InvalidFrameLine(bad->first, bad->second)});
      observer->OnSkippedPair(result.skipped.back());
      continue;
    }
    slot_pairs.emplace_back(result.slot_of[p.first], result.slot_of[p.second]);
  }
  if (slot_pairs.empty()) {
    return DataError("no pair could be matched: every pair has a bad frame (" +
                     bad_frames.begin()->second + "); nothing was written");
  }
  StatusOr<std::vector<PairCorrespondences>> matched = MatchFramePairs(
      result.frames, slot_pairs, options_.front_end, options_.num_threads);
  if (!matched.ok()) return matched.status();
  result.pairs = std::move(*matched);
  return result;
}

}  // namespace bundle
