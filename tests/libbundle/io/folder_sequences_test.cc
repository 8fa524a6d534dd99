// ICL-NUIM, 7-Scenes and Redwood folders, on fixtures written here.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "libbundle/io/sequence.h"
#include "libbundle/io/trajectory_io.h"
#include "tests/libbundle/io/sequence_fixtures.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::ScopedTempDir;
using testing::WriteTextFile;

std::string FrameStem(int i) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame-%06d", i);
  return name;
}

// A 7-Scenes sequence folder with `n` frames; pose k translates x by k.
void WriteSevenScenes(const std::string& dir, int n) {
  for (int k = 0; k < n; ++k) {
    testing::WritePng(dir + "/" + FrameStem(k) + ".color.png",
                      testing::FixtureColor(k));
    cv::Mat raw = testing::FixtureRawDepth(1500);
    raw.at<uint16_t>(1, 1) = 65535;
    testing::WritePng(dir + "/" + FrameStem(k) + ".depth.png", raw);
    WriteTextFile(
        dir + "/" + FrameStem(k) + ".pose.txt",
        "1 0 0 " + std::to_string(k) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  }
}

TEST(SevenScenes, ReadsFramesPosesAndInvalidDepth) {
  ScopedTempDir dir;
  WriteSevenScenes(dir.path(), 3);
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "7scenes");
  EXPECT_EQ(info.camera.name, "7scenes");
  EXPECT_EQ(info.depth_scale, 1000.0);
  EXPECT_EQ(info.num_gt_exact, 3);
  ASSERT_EQ((*reader)->NumFrames(), 3);
  EXPECT_NEAR((*reader)->Frame(2).timestamp, 2.0 / 30.0, 1e-12);
  EXPECT_NEAR((*reader)->Frame(2).world_from_cam_gt->translation().x(), 2.0,
              1e-12);
  // Names that are not frame-NNNNNN.color.png (six digits) are no frames.
  for (const char* stray :
       {"frame-00003.color.png", "frame-00000x.color.png",
        "frame-0000003.color.png", "frame-000003.color.png.bak"}) {
    WriteTextFile(dir.File(stray), "not an image");
  }
  reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ((*reader)->NumFrames(), 3);

  SequenceOptions options;
  options.camera = testing::WriteFixtureCamera(dir.path());
  reader = OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok());
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(1);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_FLOAT_EQ(frame->depth.at<float>(2, 2), 1.5f);
  EXPECT_EQ(frame->depth.at<float>(1, 1), 0.0f);  // 65535 = invalid
  EXPECT_EQ(frame->depth.at<float>(0, 0), 0.0f);
}

TEST(SevenScenes, MissingDepthAndBadPoseAreReported) {
  ScopedTempDir dir;
  WriteSevenScenes(dir.path(), 3);
  std::filesystem::remove(dir.File(FrameStem(1) + ".depth.png"));
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("frame-000001.depth.png is "
                                           "missing"),
            std::string::npos)
      << reader.status().message();

  WriteSevenScenes(dir.path(), 3);
  WriteTextFile(dir.File(FrameStem(2) + ".pose.txt"),
                "1 0 0 0\n0 1 0 nan\n0 0 1 0\n0 0 0 1\n");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("frame-000002.pose.txt:2: bad "
                                           "matrix entry 'nan'"),
            std::string::npos)
      << reader.status().message();
  WriteTextFile(dir.File(FrameStem(2) + ".pose.txt"), "1 0 0\n");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find(":1: expected 4 numbers, got 3"),
            std::string::npos)
      << reader.status().message();

  // A hole in the numbering.
  WriteSevenScenes(dir.path(), 3);
  testing::WritePng(dir.File(FrameStem(5) + ".color.png"),
                    testing::FixtureColor(5));
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("frame-000003.color.png is "
                                           "missing"),
            std::string::npos)
      << reader.status().message();
}

TEST(IclNuim, DepthFirstAssociationsAndFreiburgGroundTruth) {
  ScopedTempDir dir;
  std::string associations;
  std::string gt;
  for (int k = 0; k < 3; ++k) {
    const std::string n = std::to_string(k);
    testing::WritePng(dir.File("rgb/" + n + ".png"), testing::FixtureColor(k));
    testing::WritePng(dir.File("depth/" + n + ".png"),
                      testing::FixtureRawDepth(5000));
    associations += n + " depth/" + n + ".png " + n + " rgb/" + n + ".png\n";
    gt += n + " " + n + " 0 0 0 0 0 1\n";
  }
  WriteTextFile(dir.File("associations.txt"), associations);
  WriteTextFile(dir.File("livingRoom0.gt.freiburg"), gt);
  StatusOr<std::string> format = DetectSequenceFormat(dir.path());
  ASSERT_TRUE(format.ok());
  EXPECT_EQ(*format, "icl");
  SequenceOptions options;
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "icl");
  EXPECT_EQ(info.camera.name, "icl_nuim");
  EXPECT_EQ(info.camera.fy, 480.0);
  EXPECT_EQ(info.depth_scale, 5000.0);
  EXPECT_EQ(info.num_gt_exact, 3);
  ASSERT_EQ((*reader)->NumFrames(), 3);
  EXPECT_EQ((*reader)->Frame(1).color_path, dir.File("rgb/1.png"));
  EXPECT_EQ((*reader)->Frame(1).depth_path, dir.File("depth/1.png"));
  EXPECT_EQ((*reader)->Frame(2).world_from_cam_gt->translation().x(), 2.0);

  options.camera = testing::WriteFixtureCamera(dir.path());
  reader = OpenSequence(dir.path(), options);
  ASSERT_TRUE(reader.ok());
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(2);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_EQ(frame->color.at<cv::Vec3b>(0, 0), cv::Vec3b(2, 4, 6));
  EXPECT_FLOAT_EQ(frame->depth.at<float>(3, 3), 1.0f);
}

TEST(IclNuim, BadAssociationsNameTheLine) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("associations.txt"),
                "0 depth/0.png 0 rgb/0.png\n1 depth/1.png 1\n");
  WriteTextFile(dir.File("x.gt.freiburg"), "0 0 0 0 0 0 0 1\n");
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("associations.txt:2: expected"),
            std::string::npos)
      << reader.status().message();
  WriteTextFile(dir.File("associations.txt"),
                "1 depth/0.png 1 rgb/0.png\n1 depth/1.png 1 rgb/1.png\n");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find(
                "associations.txt:2: duplicate colour timestamp 1"),
            std::string::npos)
      << reader.status().message();
}

// A Redwood folder: color/, depth/, camera_intrinsic.json, trajectory.log.
void WriteRedwood(const std::string& dir, int n, bool with_log) {
  Trajectory trajectory;
  for (int k = 0; k < n; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d", k);
    testing::WritePng(dir + "/color/" + name + ".jpg",
                      testing::FixtureColor(k));
    testing::WritePng(dir + "/depth/" + name + ".png",
                      testing::FixtureRawDepth(2000));
    StampedPose pose;
    pose.timestamp = k;
    pose.world_from_cam =
        Pose3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, k, 0));
    pose.valid = k != 1;  // frame 1 has no pose: left out of the .log
    trajectory.push_back(pose);
  }
  WriteTextFile(dir + "/camera_intrinsic.json",
                R"({"width": 8, "height": 6,
                    "intrinsic_matrix": [10, 0, 0, 0, 11, 0, 3.5, 2.5, 1]})");
  if (with_log) {
    CHECK(WriteRedwoodLog(dir + "/trajectory.log", trajectory).ok());
  }
}

TEST(Redwood, ReadsIntrinsicsImagesAndLog) {
  ScopedTempDir dir;
  WriteRedwood(dir.path(), 3, true);
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "redwood");
  EXPECT_EQ(info.camera.width, 8);
  EXPECT_EQ(info.camera.fx, 10.0);
  EXPECT_EQ(info.camera.fy, 11.0);
  EXPECT_EQ(info.camera.cx, 3.5);
  EXPECT_NE(info.camera_reason.find("camera_intrinsic.json"),
            std::string::npos);
  EXPECT_EQ(info.depth_scale, 1000.0);
  ASSERT_EQ((*reader)->NumFrames(), 3);
  EXPECT_EQ(info.num_gt_exact, 2);
  // Frame 1 lies between poses 0 and 2, 1/30 s from each: interpolated.
  EXPECT_EQ(info.num_gt_interpolated, 1);
  EXPECT_TRUE((*reader)->Frame(1).gt_interpolated);
  EXPECT_NEAR((*reader)->Frame(1).world_from_cam_gt->translation().y(), 1.0,
              1e-9);
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(2);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  EXPECT_FLOAT_EQ(frame->depth.at<float>(2, 2), 2.0f);
}

TEST(Redwood, ErrorsAndFallbacks) {
  ScopedTempDir dir;
  WriteRedwood(dir.path(), 2, false);
  std::filesystem::remove(dir.File("camera_intrinsic.json"));
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir.path());
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ((*reader)->info().camera.name, "primesense_default");
  EXPECT_NE((*reader)->info().camera_reason.find("no camera_intrinsic.json"),
            std::string::npos);
  EXPECT_TRUE((*reader)->info().groundtruth_path.empty());

  WriteTextFile(dir.File("camera_intrinsic.json"), "{\"width\": 8,");
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("camera_intrinsic.json: invalid "
                                           "JSON"),
            std::string::npos)
      << reader.status().message();

  WriteRedwood(dir.path(), 2, false);
  testing::WritePng(dir.File("depth/000009.png"), testing::FixtureRawDepth(1));
  reader = OpenSequence(dir.path());
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("color/ has 2 images but depth/ "
                                           "has 3"),
            std::string::npos)
      << reader.status().message();
}

TEST(Detection, PicksEachFormatAndExplainsFailure) {
  ScopedTempDir dir;
  WriteSevenScenes(dir.File("seven"), 1);
  WriteRedwood(dir.File("redwood"), 1, false);
  WriteTextFile(dir.File("tum/rgb.txt"), "1 rgb/a.png\n");
  WriteTextFile(dir.File("tum/depth.txt"), "1 depth/a.png\n");
  WriteTextFile(dir.File("tumassoc/associations.txt"),
                "1305031102.1 rgb/a.png 1305031102.1 depth/a.png\n");
  WriteTextFile(dir.File("iclassoc/associations.txt"),
                "0 depth/0.png 0 rgb/0.png\n");
  WriteTextFile(dir.File("empty/readme.txt"), "nothing\n");
  EXPECT_EQ(*DetectSequenceFormat(dir.File("seven")), "7scenes");
  EXPECT_EQ(*DetectSequenceFormat(dir.File("redwood")), "redwood");
  EXPECT_EQ(*DetectSequenceFormat(dir.File("tum")), "tum");
  EXPECT_EQ(*DetectSequenceFormat(dir.File("tumassoc")), "tum");
  EXPECT_EQ(*DetectSequenceFormat(dir.File("iclassoc")), "icl");
  StatusOr<std::string> unknown = DetectSequenceFormat(dir.File("empty"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("cannot tell the format"),
            std::string::npos);
  StatusOr<std::string> missing = DetectSequenceFormat(dir.File("nope"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  // An explicit format overrides detection.
  SequenceOptions options;
  options.format = "7scenes";
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.File("tum"), options);
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("no frame-XXXXXX.color.png"),
            std::string::npos);
  options.format = "tum";
  reader = OpenSequence(dir.File("tum/rgb.txt"), options);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kDataError);
  EXPECT_NE(reader.status().message().find("is not a folder"),
            std::string::npos);
}

TEST(SequenceOptions, ValidateNamesTheKey) {
  SequenceOptions options;
  std::string error;
  EXPECT_TRUE(options.Validate(&error));
  options.format = "kitti";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error,
            "sequence.format = 'kitti'; must be one of auto, tum, icl, "
            "7scenes, redwood, sens");
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence("/tmp", options);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kInvalidArgument);
  options = SequenceOptions();
  options.depth_scale = -1.0;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("sequence.depth_scale = -1"), std::string::npos);
  options = SequenceOptions();
  options.association_mode = "closest";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("sequence.association_mode"), std::string::npos);
}

TEST(AttachGroundTruth, RejectsUnsortedTrajectories) {
  Trajectory gt(2);
  gt[0].timestamp = 2.0;
  gt[1].timestamp = 1.0;
  std::vector<FrameInfo> frames(1);
  SequenceInfo info;
  Status status = AttachGroundTruth(gt, "gt.txt", {}, &frames, &info);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("gt.txt: GT timestamps not increasing"),
            std::string::npos);
}

}  // namespace
}  // namespace bundle
