// RGB-D sequences: one streaming reader interface for every dataset format.
//
// A SequenceReader knows its frame list (timestamps, file names, ground truth)
// from the start and reads the images of one frame on demand, so a run never
// holds the whole sequence in memory. Built-in formats (OpenSequence):
//
//   tum      TUM RGB-D: rgb.txt, depth.txt, groundtruth.txt. Colour and depth
//            are paired by nearest timestamp with |dt| < 0.02 s
//            (SequenceOptions::association_mode: every colour image with its
//            nearest depth image, or one-to-one exactly as TUM's
//            associate.py); an associations file in the
//            folder (associations.txt, association.txt, associate.txt,
//            assoc.txt, associated.txt) or SequenceOptions::associations is
//            used instead when present. The "# file: '...freiburg1...'"
//            header picks tum_fr1/2/3. Depth scale 5000.
//   icl      ICL-NUIM, TUM-format PNG release: the same lists (or only an
//            associations file, in either column order), GT in
//            groundtruth.txt or a single *.gt.freiburg. Camera icl_nuim,
//            depth scale 5000.
//   7scenes  Microsoft 7-Scenes sequence folder: frame-XXXXXX.color.png,
//            .depth.png (mm, 65535 = invalid), .pose.txt (4x4
//            world_from_cam). No timestamps: frame i is at i / 30 s.
//   redwood  Redwood / Open3D folder: color/ (or image/, rgb/), depth/ (mm),
//            camera_intrinsic.json (Open3D PinholeCameraIntrinsic), a .log
//            trajectory (Redwood format; frame id = image index). Frame i is
//            at i / 30 s.
//   sens     ScanNet / BundleFusion .sens file (see sens_io.h), or a folder
//            holding exactly one.
//
// Auto-detection ("auto") looks, in order, for: a .sens file; rgb.txt +
// depth.txt (icl when a *.gt.freiburg is beside them, else tum); an
// associations file (icl when a *.gt.freiburg is beside it or its first
// timestamp is below 1e6, i.e. a frame number, else tum);
// frame-000000.color.png (7scenes); color/|image/|rgb/ + depth/ (redwood).
//
// Camera: SequenceOptions::camera (a preset name or YAML file) wins;
// otherwise what the data says (TUM header, ICL and 7-Scenes fixed cameras,
// camera_intrinsic.json, .sens header); otherwise primesense_default.
// SequenceInfo::camera_reason says which and why.
//
// Ground truth per frame, by the colour timestamp: the pose interpolated
// between the GT poses bracketing the frame (Interpolate: slerp + lerp) when
// both are within gt_max_interpolation_dt (0.1 s); at the ends of the GT, the
// nearest GT pose when |dt| <= gt_max_dt (0.02 s); otherwise none. A frame
// with a GT pose within gt_max_dt counts as exact, one without as
// interpolated across a gap (FrameInfo::gt_interpolated). Interpolating
// matters: motion capture runs at 100-120 Hz, so the nearest pose is up to
// ~5 ms off the frame (~2 mm at 0.35 m/s, and the rotation over 5 ms).
// Stretches of GT with poses farther apart than 2 * gt_max_dt that affect at
// least one frame are reported in SequenceInfo::gt_gaps; no frame is dropped
// for missing GT.
//
// Errors: a missing or empty list, wrong arity, unparsable, NaN, unsorted or
// duplicate timestamps give a Status naming "file:line". Image errors
// (missing, corrupt, 8-bit depth, size mismatch) come from ReadFrame naming
// the frame and the file.
#ifndef LIBBUNDLE_IO_SEQUENCE_H_
#define LIBBUNDLE_IO_SEQUENCE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "libbundle/geometry/camera.h"
#include "libbundle/geometry/pose.h"
#include "libbundle/io/trajectory_io.h"
#include "libbundle/util/status.h"

namespace bundle {

struct SequenceOptions {
  // auto | tum | icl | 7scenes | redwood | sens.
  std::string format = "auto";
  // A camera preset (camera_presets.h) or a camera YAML file; "" = what the
  // data says, else primesense_default.
  std::string camera = "";
  // Raw depth units per metre; 0 = the format's own (TUM/ICL 5000,
  // 7-Scenes/Redwood 1000, .sens header).
  double depth_scale = 0.0;
  // Ground-truth trajectory (TUM or .log) replacing the one in the sequence;
  // "" = the sequence's own, if any.
  std::string groundtruth = "";
  // TUM/ICL associations file to use instead of pairing rgb.txt and
  // depth.txt; "" = one found in the folder, if any.
  std::string associations = "";
  // A frame with a GT pose within this time has exact GT (seconds); at the
  // ends of the GT that pose is used as is.
  double gt_max_dt = 0.02;
  // GT poses before and after the frame, both within this time (seconds),
  // are interpolated.
  double gt_max_interpolation_dt = 0.1;
  // How rgb.txt and depth.txt are paired (when no associations file is
  // used): "nearest" gives every colour image its nearest depth image
  // within association_max_dt (a depth image may serve two colour images;
  // no colour frame is lost); "associate_py" pairs one-to-one exactly as
  // TUM's associate.py (greedy by smallest |dt|, each image used once; on
  // fr1/xyz this leaves about 2% of the colour images unpaired).
  std::string association_mode = "nearest";
  // Max |dt| between a colour image and its depth image when pairing
  // rgb.txt and depth.txt (seconds; associate.py's max_difference).
  double association_max_dt = 0.02;

  // Checks the values; the message names the key, e.g.
  // "sequence.format = 'foo'; must be one of auto, tum, ...".
  bool Validate(std::string* error) const;
};

// The format names SequenceOptions::format accepts besides "auto".
const std::vector<std::string>& SequenceFormatNames();

struct FrameInfo {
  int index = 0;                 // position in the sequence, 0-based
  double timestamp = 0.0;        // seconds, of the colour image
  double depth_timestamp = 0.0;  // seconds, of the depth image
  std::string color_path;        // file the colour image is read from
  std::string depth_path;        // file the depth image is read from
  // Ground truth, when the sequence has it for this frame.
  std::optional<Pose3d> world_from_cam_gt;
  // No GT pose within gt_max_dt: the pose was interpolated across a gap.
  bool gt_interpolated = false;
};

struct RgbdFrame {
  FrameInfo info;
  cv::Mat color;  // CV_8UC3 BGR
  cv::Mat depth;  // CV_32FC1 metres, 0 = missing; same size as color
};

// A stretch of ground truth without poses near some frames.
struct GtGap {
  // The GT poses around the gap (seconds); begin = -inf / end = +inf when
  // the frames lie before the first / after the last GT pose.
  double begin = 0.0;
  double end = 0.0;
  int first_frame = 0;  // the frames in the gap without an exact GT pose
  int last_frame = 0;
  int num_interpolated = 0;  // of those, with an interpolated pose
  int num_missing = 0;       // and with none
};

struct SequenceInfo {
  std::string format;  // tum, icl, 7scenes, redwood, sens, or a module's own
  std::string path;    // what was opened
  CameraIntrinsics camera;
  std::string camera_reason;     // why this camera, for the user
  double depth_scale = 5000.0;   // raw depth units per metre
  int depth_invalid_value = -1;  // raw value meaning "missing" besides 0
  // Where timestamps come from (e.g. "rgb.txt", "none in the format: frame
  // index / 30 Hz").
  std::string timestamp_source;
  // Frame pairing, for TUM/ICL: how and how many images were left unpaired.
  std::string association;
  int num_unpaired_color = 0;
  int num_unpaired_depth = 0;
  int num_shared_depth = 0;  // colour frames reusing another's depth image
  // Ground truth: the file (or "" when there is none) and its valid poses.
  std::string groundtruth_path;
  int num_gt_poses = 0;
  int num_gt_exact = 0;         // frames with a GT pose within gt_max_dt
  int num_gt_interpolated = 0;  // frames with an interpolated GT pose
  int num_gt_missing = 0;       // frames without GT
  std::vector<GtGap> gt_gaps;
  // Anything else the user should know (e.g. unregistered depth).
  std::vector<std::string> notes;
};

// The streaming reader interface. Frame(i) and info() are cheap; ReadFrame
// reads the images from disk on every call. Implementations must make
// ReadFrame safe to call from several threads at once (the built-in readers
// do). Another module (e.g. the synthetic scene generator) can implement it
// directly or derive from FrameListReader below.
class SequenceReader {
 public:
  virtual ~SequenceReader() = default;
  virtual const SequenceInfo& info() const = 0;
  virtual int NumFrames() const = 0;
  // 0 <= index < NumFrames() (CHECKed).
  virtual const FrameInfo& Frame(int index) const = 0;
  // The frame's images; InvalidArgument for an index out of range, else a
  // Status naming the frame and file.
  virtual StatusOr<RgbdFrame> ReadFrame(int index) const = 0;
};

// A reader whose frame list is fixed at construction: implements everything
// but the image loading, and checks what ReadImages returns (CV_8UC3 colour,
// CV_32FC1 depth, equal sizes, the camera's size).
class FrameListReader : public SequenceReader {
 public:
  const SequenceInfo& info() const override { return info_; }
  int NumFrames() const override { return static_cast<int>(frames_.size()); }
  const FrameInfo& Frame(int index) const override;
  StatusOr<RgbdFrame> ReadFrame(int index) const override;

 protected:
  FrameListReader(SequenceInfo info, std::vector<FrameInfo> frames);
  // Loads the colour (CV_8UC3 BGR) and depth (CV_32FC1 metres) of `frame`.
  virtual Status ReadImages(const FrameInfo& frame, cv::Mat* color,
                            cv::Mat* depth) const = 0;

  SequenceInfo info_;
  std::vector<FrameInfo> frames_;
};

// Opens `path` as options.format says (or detects it). InvalidArgument for
// bad options or an unknown format name, NotFound for a missing path,
// DataError for a folder that matches no format or malformed lists.
StatusOr<std::unique_ptr<SequenceReader>> OpenSequence(
    const std::string& path, const SequenceOptions& options = {});

// The format auto-detection would pick for `path` (see above).
StatusOr<std::string> DetectSequenceFormat(const std::string& path);

// Sets info->camera and info->camera_reason: options.camera when given
// (reason "given explicitly (camera = ...)"), else *from_data with
// `data_reason` when from_data != nullptr, else primesense_default with
// `data_reason` saying why the data names none.
Status ChooseCamera(const SequenceOptions& options,
                    const CameraIntrinsics* from_data,
                    const std::string& data_reason, SequenceInfo* info);

// Attaches `groundtruth` (valid poses, strictly increasing timestamps) to the
// frames by their colour timestamps as described above, and fills the GT
// counts and gaps of *info. `groundtruth_path` names the file in messages.
// DataError when the trajectory is not sorted.
Status AttachGroundTruth(const Trajectory& groundtruth,
                         const std::string& groundtruth_path,
                         const SequenceOptions& options,
                         std::vector<FrameInfo>* frames, SequenceInfo* info);

}  // namespace bundle

#endif  // LIBBUNDLE_IO_SEQUENCE_H_
