#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "libbundle/io/sequence.h"
#include "tests/libbundle/io/sequence_fixtures.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::ScopedTempDir;
using testing::WriteTextFile;

constexpr char kHeader[] =
    "# color images\n# file: 'rgbd_dataset_freiburg2_desk.bag'\n"
    "# timestamp filename\n";

// A TUM folder: colour at t = 10.0 + 0.1 k, depth slightly off, GT at
// 100 Hz with a hole.
struct TumFixture {
  explicit TumFixture(const std::string& dir, int num_frames = 4) : path(dir) {
    std::string rgb = kHeader, depth = "# depth maps\n";
    for (int k = 0; k < num_frames; ++k) {
      const std::string t = std::to_string(10.0 + 0.1 * k);
      const std::string td = std::to_string(10.0 + 0.1 * k + 0.005);
      rgb += t + " rgb/" + t + ".png\n";
      depth += td + " depth/" + td + ".png\n";
      testing::WritePng(dir + "/rgb/" + t + ".png", testing::FixtureColor(k));
      testing::WritePng(dir + "/depth/" + td + ".png",
                        testing::FixtureRawDepth(5000 + 1000 * k));
    }
    WriteTextFile(dir + "/rgb.txt", rgb);
    WriteTextFile(dir + "/depth.txt", depth);
  }
  std::string path;
};

SequenceOptions FixtureOptions(const std::string& dir) {
  SequenceOptions options;
  options.camera = testing::WriteFixtureCamera(dir);
  return options;
}

TEST(TumSequence, ReadsFramesInMetresAndPicksTheFreiburgCamera) {
  ScopedTempDir dir;
  TumFixture fixture(dir.path());
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "tum");
  EXPECT_EQ(info.camera.name, "tum_fr2");
  EXPECT_NE(info.camera_reason.find("freiburg2"), std::string::npos)
      << info.camera_reason;
  EXPECT_EQ(info.depth_scale, 5000.0);
  ASSERT_EQ((*reader)->NumFrames(), 4);
  EXPECT_DOUBLE_EQ((*reader)->Frame(2).timestamp, 10.2);
  EXPECT_DOUBLE_EQ((*reader)->Frame(2).depth_timestamp, 10.205);
  EXPECT_FALSE((*reader)->Frame(0).world_from_cam_gt.has_value());
  EXPECT_TRUE(info.groundtruth_path.empty());
  EXPECT_EQ(info.num_gt_missing, 4);

  // The tum_fr2 camera is 640x480: reading the 8x6 fixture names both sizes.
  StatusOr<RgbdFrame> mismatch = (*reader)->ReadFrame(0);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.status().message().find("8x6 but camera 'tum_fr2'"),
            std::string::npos)
      << mismatch.status().message();

  StatusOr<std::unique_ptr<SequenceReader>> with_camera =
      OpenSequence(dir.path(), FixtureOptions(dir.path()));
  ASSERT_TRUE(with_camera.ok()) << with_camera.status().ToString();
  EXPECT_NE((*with_camera)->info().camera_reason.find("given explicitly"),
            std::string::npos);
  StatusOr<RgbdFrame> frame = (*with_camera)->ReadFrame(2);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->color.type(), CV_8UC3);
  EXPECT_EQ(frame->color.at<cv::Vec3b>(0, 0), cv::Vec3b(2, 4, 6));
  EXPECT_EQ(frame->depth.type(), CV_32FC1);
  EXPECT_EQ(frame->depth.at<float>(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(frame->depth.at<float>(3, 3), 7000.0f / 5000.0f);
  EXPECT_EQ(frame->info.index, 2);
  EXPECT_FALSE((*with_camera)->ReadFrame(4).ok());
}

TEST(TumSequence, AssociatesLikeAssociatePy) {
  ScopedTempDir dir;
  // Colour 1.00 1.03 1.06; depth 1.01 1.025 1.07 1.20. associate.py pairs
  // by smallest |dt| first: (1.03, 1.025) 0.005, (1.00, 1.01) 0.01,
  // (1.06, 1.07) 0.01; 1.20 stays unpaired. Both modes agree here.
  WriteTextFile(dir.File("rgb.txt"),
                "1.00 rgb/a.png\n1.03 rgb/b.png\n1.06 rgb/c.png\n");
  WriteTextFile(dir.File("depth.txt"),
                "1.01 depth/a.png\n1.025 depth/b.png\n1.07 depth/c.png\n"
                "1.20 depth/d.png\n");
  for (const char* mode : {"nearest", "associate_py"}) {
    SCOPED_TRACE(mode);
    SequenceOptions options;
    options.association_mode = mode;
    StatusOr<std::unique_ptr<SequenceReader>> reader =
        OpenSequence(dir.path(), options);
    ASSERT_TRUE(reader.ok()) << reader.status().ToString();
    ASSERT_EQ((*reader)->NumFrames(), 3);
    EXPECT_EQ((*reader)->Frame(0).depth_timestamp, 1.01);
    EXPECT_EQ((*reader)->Frame(1).depth_timestamp, 1.025);
    EXPECT_EQ((*reader)->Frame(2).depth_timestamp, 1.07);
    EXPECT_EQ((*reader)->info().num_unpaired_depth, 1);
    EXPECT_EQ((*reader)->info().num_unpaired_color, 0);
    EXPECT_EQ((*reader)->info().num_shared_depth, 0);
    // No freiburg header: the fallback camera, with the reason.
    EXPECT_EQ((*reader)->info().camera.name, "primesense_default");
    EXPECT_NE((*reader)->info().camera_reason.find("fell back"),
              std::string::npos);
  }
}

TEST(TumSequence, AssociatePyUsesEachImageOnceNearestKeepsEveryColour) {
  ScopedTempDir dir;
  // Both colour images are nearest to depth 2.010. associate.py gives it to
  // the closer 2.012 and pairs 2.000 with 1.985 (|dt| 0.015 < 0.02);
  // "nearest" gives 2.010 to both.
  WriteTextFile(dir.File("rgb.txt"), "2.000 rgb/a.png\n2.012 rgb/b.png\n");
  WriteTextFile(dir.File("depth.txt"),
                "1.985 depth/a.png\n2.010 depth/b.png\n");
  SequenceOptions options;
  options.association_mode = "associate_py";
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_EQ((*reader)->NumFrames(), 2);
  EXPECT_EQ((*reader)->Frame(0).depth_timestamp, 1.985);
  EXPECT_EQ((*reader)->Frame(1).depth_timestamp, 2.010);

  // Colour 3.0 3.03; depth 3.015 only: associate.py keeps one frame.
  WriteTextFile(dir.File("rgb.txt"), "3.0 rgb/a.png\n3.03 rgb/b.png\n");
  WriteTextFile(dir.File("depth.txt"), "3.015 depth/a.png\n");
  reader = OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ((*reader)->NumFrames(), 1);
  EXPECT_EQ((*reader)->info().num_unpaired_color, 1);
  options.association_mode = "nearest";
  reader = OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_EQ((*reader)->NumFrames(), 2);
  EXPECT_EQ((*reader)->Frame(1).depth_timestamp, 3.015);
  EXPECT_EQ((*reader)->info().num_shared_depth, 1);
  EXPECT_EQ((*reader)->info().num_unpaired_color, 0);
}

TEST(TumSequence, AssociationsFileIsHonoured) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("rgb.txt"), std::string(kHeader) + "1.0 rgb/a.png\n");
  WriteTextFile(dir.File("depth.txt"), "1.0 depth/a.png\n");
  // The associations file pairs differently from what rgb.txt would give.
  WriteTextFile(
      dir.File("associations.txt"),
      "5.0 rgb/x.png 5.1 depth/x.png\n6.0 rgb/y.png 6.1 depth/y.png\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  ASSERT_EQ((*reader)->NumFrames(), 2);
  EXPECT_EQ((*reader)->Frame(1).timestamp, 6.0);
  EXPECT_EQ((*reader)->Frame(1).depth_timestamp, 6.1);
  EXPECT_EQ((*reader)->Frame(1).color_path, dir.File("rgb/y.png"));
  EXPECT_EQ((*reader)->Frame(1).depth_path, dir.File("depth/y.png"));
  EXPECT_NE((*reader)->info().association.find("associations.txt"),
            std::string::npos);
  // rgb.txt's header still names the camera.
  EXPECT_EQ((*reader)->info().camera.name, "tum_fr2");
}

TEST(TumSequence, GroundTruthExactInterpolatedAndGaps) {
  ScopedTempDir dir;
  // Frames at 10.0, 10.1, 10.2, 10.3; GT at 9.99, 10.05, 10.15, 10.23:
  //   10.0: 0.01 from 9.99                   -> exact, interpolated between
  //         9.99 and 10.05 (x = 1/6), not the nearest pose (x = 0)
  //   10.1: 0.05 either side (10.05, 10.15)  -> interpolated, x = 1.5
  //   10.2: 0.05 / 0.03 (10.15, 10.23)       -> interpolated, x = 2.625
  //   10.3: after the last pose              -> none
  TumFixture fixture(dir.path());
  WriteTextFile(dir.File("groundtruth.txt"),
                "# ground truth trajectory\n"
                "9.99 0 0 0 0 0 0 1\n"
                "10.05 1 0 0 0 0 0 1\n"
                "10.15 2 0 0 0 0 0 1\n"
                "10.23 3 0 0 0 0 0 1\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.groundtruth_path, dir.File("groundtruth.txt"));
  EXPECT_EQ(info.num_gt_poses, 4);
  EXPECT_EQ(info.num_gt_exact, 1);
  EXPECT_EQ(info.num_gt_interpolated, 2);
  EXPECT_EQ(info.num_gt_missing, 1);
  EXPECT_FALSE((*reader)->Frame(0).gt_interpolated);
  EXPECT_NEAR((*reader)->Frame(0).world_from_cam_gt->translation().x(),
              1.0 / 6.0, 1e-9);
  const FrameInfo& f1 = (*reader)->Frame(1);
  ASSERT_TRUE(f1.world_from_cam_gt.has_value());
  EXPECT_TRUE(f1.gt_interpolated);
  EXPECT_NEAR(f1.world_from_cam_gt->translation().x(), 1.5, 1e-9);
  EXPECT_NEAR((*reader)->Frame(2).world_from_cam_gt->translation().x(), 2.625,
              1e-9);
  EXPECT_FALSE((*reader)->Frame(3).world_from_cam_gt.has_value());
  ASSERT_EQ(info.gt_gaps.size(), 3u);
  EXPECT_EQ(info.gt_gaps[0].begin, 10.05);
  EXPECT_EQ(info.gt_gaps[0].end, 10.15);
  EXPECT_EQ(info.gt_gaps[0].first_frame, 1);
  EXPECT_EQ(info.gt_gaps[0].last_frame, 1);
  EXPECT_EQ(info.gt_gaps[0].num_interpolated, 1);
  EXPECT_EQ(info.gt_gaps[2].begin, 10.23);
  EXPECT_TRUE(std::isinf(info.gt_gaps[2].end));
  EXPECT_EQ(info.gt_gaps[2].num_missing, 1);

  // GT at 9.99, 10.05, 10.35: frames 1-3 lie in one 0.3 s hole, each more
  // than 0.1 s from one side: one gap, three frames without GT.
  WriteTextFile(dir.File("groundtruth.txt"),
                "9.99 0 0 0 0 0 0 1\n10.05 1 0 0 0 0 0 1\n"
                "10.35 4 0 0 0 0 0 1\n");
  reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info2 = (*reader)->info();
  EXPECT_EQ(info2.num_gt_exact, 1);
  EXPECT_EQ(info2.num_gt_missing, 3);
  ASSERT_EQ(info2.gt_gaps.size(), 1u);
  EXPECT_EQ(info2.gt_gaps[0].begin, 10.05);
  EXPECT_EQ(info2.gt_gaps[0].end, 10.35);
  EXPECT_EQ(info2.gt_gaps[0].first_frame, 1);
  EXPECT_EQ(info2.gt_gaps[0].last_frame, 3);
  EXPECT_EQ(info2.gt_gaps[0].num_missing, 3);
  EXPECT_EQ((*reader)->NumFrames(), 4);
}

TEST(TumSequence, FramesBeyondTheGroundTruthHaveNone) {
  ScopedTempDir dir;
  TumFixture fixture(dir.path());
  WriteTextFile(dir.File("groundtruth.txt"),
                "10.0 0 0 0 0 0 0 1\n10.11 1 0 0 0 0 0 1\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.num_gt_exact, 2);  // 10.0 and 10.1 (0.01 from 10.11)
  EXPECT_EQ(info.num_gt_missing, 2);
  // 10.0: no GT pose before it, so the pose at 10.0 as is; 10.1: between
  // 10.0 and 10.11.
  EXPECT_NEAR((*reader)->Frame(0).world_from_cam_gt->translation().x(), 0.0,
              1e-12);
  EXPECT_NEAR((*reader)->Frame(1).world_from_cam_gt->translation().x(),
              0.1 / 0.11, 1e-9);
  ASSERT_EQ(info.gt_gaps.size(), 1u);
  EXPECT_EQ(info.gt_gaps[0].begin, 10.11);
  EXPECT_TRUE(std::isinf(info.gt_gaps[0].end));
  EXPECT_EQ(info.gt_gaps[0].first_frame, 2);
  EXPECT_EQ(info.gt_gaps[0].last_frame, 3);
  EXPECT_EQ(info.gt_gaps[0].num_missing, 2);
  // No frame is dropped.
  EXPECT_EQ((*reader)->NumFrames(), 4);
}

// Opens a folder with the given rgb.txt (depth.txt mirrors a valid list)
// and returns the error message.
std::string ErrorForRgbList(const std::string& rgb) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("rgb.txt"), rgb);
  WriteTextFile(dir.File("depth.txt"), "1.0 depth/a.png\n2.0 depth/b.png\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  EXPECT_FALSE(reader.ok());
  if (reader.ok()) return "";
  EXPECT_EQ(reader.status().code(), StatusCode::kDataError);
  // Strip the temp folder so the tests can compare the rest.
  std::string message = reader.status().message();
  const size_t pos = message.find(dir.path());
  if (pos != std::string::npos) message.erase(pos, dir.path().size());
  return message;
}

TEST(TumSequence, BadListsNameFileAndLine) {
  EXPECT_EQ(ErrorForRgbList("# c\n1.0 rgb/a.png\n2.0\n"),
            "colour list: /rgb.txt:3: expected 'timestamp filename', got 1 "
            "fields");
  EXPECT_EQ(ErrorForRgbList("1.0 rgb/a.png\nabc rgb/b.png\n"),
            "colour list: /rgb.txt:2: bad timestamp 'abc'");
  EXPECT_EQ(ErrorForRgbList("1.0 rgb/a.png\nnan rgb/b.png\n"),
            "colour list: /rgb.txt:2: timestamp nan is not finite");
  EXPECT_EQ(ErrorForRgbList("2.0 rgb/a.png\n1.0 rgb/b.png\n"),
            "colour list: /rgb.txt:2: timestamp 1.0 is before the previous "
            "one 2 (line 1); timestamps must be sorted");
  EXPECT_EQ(ErrorForRgbList("1.0 rgb/a.png\n\n1.0 rgb/b.png\n"),
            "colour list: /rgb.txt:3: duplicate timestamp 1.0 (also on line "
            "1)");
  EXPECT_EQ(ErrorForRgbList("# only comments\n"),
            "colour list: /rgb.txt: empty list (no 'timestamp filename' "
            "lines)");
}

TEST(TumSequence, MissingListsAndNoPairs) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("rgb.txt"), "1.0 rgb/a.png\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.path(), [] {
        SequenceOptions options;
        options.format = "tum";
        return options;
      }());
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kNotFound);
  EXPECT_NE(reader.status().message().find("depth.txt' does not exist"),
            std::string::npos)
      << reader.status().message();

  WriteTextFile(dir.File("depth.txt"), "1.5 depth/a.png\n");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("no colour image"),
            std::string::npos)
      << reader.status().message();
}

TEST(TumSequence, BadGroundTruthNamesFileAndLine) {
  ScopedTempDir dir;
  TumFixture fixture(dir.path());
  WriteTextFile(dir.File("groundtruth.txt"),
                "10.0 0 0 0 0 0 0 1\n10.1 nan 0 0 0 0 0 1\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("groundtruth.txt:2"),
            std::string::npos)
      << reader.status().message();
  WriteTextFile(dir.File("groundtruth.txt"), "10.0 0 0 0 0 0 1\n");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("groundtruth.txt:1"),
            std::string::npos)
      << reader.status().message();
}

TEST(TumSequence, MissingAndBadImagesNameTheFrame) {
  ScopedTempDir dir;
  TumFixture fixture(dir.path());
  const SequenceOptions options = FixtureOptions(dir.path());
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok());
  const FrameInfo& frame1 = (*reader)->Frame(1);
  std::filesystem::remove(frame1.color_path);
  StatusOr<RgbdFrame> missing = (*reader)->ReadFrame(1);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(
      missing.status().message().find("frame 1: colour image '" +
                                      frame1.color_path + "' does not exist"),
      std::string::npos)
      << missing.status().message();

  // 8-bit depth.
  const FrameInfo& frame2 = (*reader)->Frame(2);
  testing::WritePng(frame2.depth_path,
                    cv::Mat(testing::kFixtureHeight, testing::kFixtureWidth,
                            CV_8UC1, cv::Scalar(9)));
  StatusOr<RgbdFrame> eight_bit = (*reader)->ReadFrame(2);
  ASSERT_FALSE(eight_bit.ok());
  EXPECT_NE(eight_bit.status().message().find("is 8-bit; expected 16-bit PNG"),
            std::string::npos);

  // Colour and depth of different sizes.
  const FrameInfo& frame3 = (*reader)->Frame(3);
  testing::WritePng(frame3.depth_path, cv::Mat(3, 4, CV_16UC1, cv::Scalar(1)));
  StatusOr<RgbdFrame> mismatch = (*reader)->ReadFrame(3);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.status().message().find("colour is 8x6 but depth is 4x3"),
            std::string::npos)
      << mismatch.status().message();
  EXPECT_NE(mismatch.status().message().find(frame3.depth_path),
            std::string::npos);
}

TEST(TumSequence, SharedFr1Xyz300) {
  const std::string path = testing::SharedDataPath("tum_fr1_xyz_300");
  if (path.empty()) GTEST_SKIP() << "shared data tum_fr1_xyz_300 absent";
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "tum");
  EXPECT_EQ((*reader)->NumFrames(), 300);
  EXPECT_EQ(info.num_unpaired_color, 0);
  EXPECT_EQ(info.camera.name, "tum_fr1");
  EXPECT_DOUBLE_EQ(info.camera.fx, 517.306408);
  EXPECT_DOUBLE_EQ(info.camera.k1, 0.262383);
  EXPECT_EQ(info.num_gt_missing, 0);
  EXPECT_EQ(info.num_gt_exact + info.num_gt_interpolated, 300);
  EXPECT_GT(info.num_gt_interpolated, 0);
  ASSERT_FALSE(info.gt_gaps.empty());
  bool found_gap = false;
  for (const GtGap& gap : info.gt_gaps) {
    if (gap.begin < 1305031108.85 && gap.end > 1305031108.84) found_gap = true;
  }
  EXPECT_TRUE(found_gap);
  for (int i = 0; i < (*reader)->NumFrames(); ++i) {
    ASSERT_TRUE((*reader)->Frame(i).world_from_cam_gt.has_value()) << i;
  }
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(0);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->color.cols, 640);
  EXPECT_EQ(frame->depth.rows, 480);
  EXPECT_DOUBLE_EQ(frame->info.timestamp, 1305031102.175304);
  EXPECT_DOUBLE_EQ(frame->info.depth_timestamp, 1305031102.160407);

  // TUM's associate.py, one-to-one, leaves 6 of the 300 colour images
  // unpaired on this data (checked against the Python script).
  SequenceOptions one_to_one;
  one_to_one.association_mode = "associate_py";
  StatusOr<std::unique_ptr<SequenceReader>> strict =
      OpenSequence(path, one_to_one);
  ASSERT_TRUE(strict.ok()) << strict.status().ToString();
  EXPECT_EQ((*strict)->NumFrames(), 294);
  EXPECT_EQ((*strict)->info().num_unpaired_color, 6);
}

}  // namespace
}  // namespace bundle
