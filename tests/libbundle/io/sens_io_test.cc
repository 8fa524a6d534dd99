#include "libbundle/io/sens_io.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/util/file_util.h"
#include "libbundle/util/parallel_for.h"
#include "tests/libbundle/io/sequence_fixtures.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

using testing::ScopedTempDir;
using testing::WriteTextFile;

// A 3-frame TUM folder with GT on frames 0 and 2 only (1 is > 0.1 s away
// from both), opened with the fixture camera.
std::unique_ptr<SequenceReader> OpenTumFixture(const std::string& dir) {
  std::string rgb, depth;
  for (int k = 0; k < 3; ++k) {
    const std::string t = std::to_string(100.0 + 0.25 * k);
    rgb += t + " rgb/" + t + ".png\n";
    depth += t + " depth/" + t + ".png\n";
    testing::WritePng(dir + "/rgb/" + t + ".png", testing::FixtureColor(k));
    cv::Mat raw = testing::FixtureRawDepth(5000 + 500 * k);
    raw.at<uint16_t>(5, 7) = 1234;
    testing::WritePng(dir + "/depth/" + t + ".png", raw);
  }
  WriteTextFile(dir + "/rgb.txt", rgb);
  WriteTextFile(dir + "/depth.txt", depth);
  WriteTextFile(dir + "/groundtruth.txt",
                "100.0 1 2 3 0 0 0 1\n100.5 4 5 6 0 0.6 0 0.8\n");
  SequenceOptions options;
  options.camera = testing::WriteFixtureCamera(dir);
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(dir, options);
  CHECK(reader.ok()) << reader.status().ToString();
  return std::move(*reader);
}

TEST(Sens, WriteThenReadBack) {
  ScopedTempDir dir;
  std::unique_ptr<SequenceReader> tum = OpenTumFixture(dir.File("tum"));
  SensWriteOptions write_options;
  write_options.color_compression = "png";  // lossless, to compare pixels
  const std::string path = dir.File("scene.sens");
  ASSERT_TRUE(WriteSens(path, *tum, write_options).ok());

  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  EXPECT_EQ(info.format, "sens");
  EXPECT_EQ(info.depth_scale, 1000.0);
  EXPECT_EQ(info.camera.width, testing::kFixtureWidth);
  EXPECT_EQ(info.camera.fx, 10.0);
  EXPECT_EQ(info.camera.cy, 2.5);
  EXPECT_NE(info.camera_reason.find(".sens header"), std::string::npos);
  ASSERT_EQ((*reader)->NumFrames(), 3);
  EXPECT_NEAR((*reader)->Frame(2).timestamp, 100.5, 1e-6);
  EXPECT_EQ(info.num_gt_exact, 2);
  EXPECT_EQ(info.num_gt_missing, 1);
  EXPECT_FALSE((*reader)->Frame(1).world_from_cam_gt.has_value());
  const Pose3d& pose = *(*reader)->Frame(2).world_from_cam_gt;
  EXPECT_NEAR(pose.translation().z(), 6.0, 1e-6);
  EXPECT_NEAR(pose.rotation().y(), 0.6, 1e-6);
  EXPECT_NEAR(pose.rotation().w(), 0.8, 1e-6);

  for (int i = 0; i < 3; ++i) {
    StatusOr<RgbdFrame> original = tum->ReadFrame(i);
    StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(i);
    ASSERT_TRUE(original.ok() && frame.ok()) << frame.status().ToString();
    EXPECT_EQ(cv::norm(original->color, frame->color, cv::NORM_INF), 0.0);
    // TUM depth (1/5000 m) stored at 1/1000 m: within half a millimetre.
    EXPECT_LE(cv::norm(original->depth, frame->depth, cv::NORM_INF), 5e-4);
    EXPECT_EQ(frame->depth.at<float>(0, 0), 0.0f);
  }

  // Through a folder holding the file, and with JPEG colour.
  write_options.color_compression = "jpeg";
  ASSERT_TRUE(CreateDirectories(dir.File("jpeg")).ok());
  ASSERT_TRUE(WriteSens(dir.File("jpeg/x.sens"), *tum, write_options).ok());
  reader = OpenSequence(dir.File("jpeg"));
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  StatusOr<RgbdFrame> jpeg = (*reader)->ReadFrame(1);
  ASSERT_TRUE(jpeg.ok()) << jpeg.status().ToString();
  EXPECT_EQ(jpeg->color.type(), CV_8UC3);
}

TEST(Sens, ReadFrameIsSafeFromSeveralThreads) {
  ScopedTempDir dir;
  std::unique_ptr<SequenceReader> tum = OpenTumFixture(dir.File("tum"));
  SensWriteOptions write_options;
  write_options.color_compression = "png";
  ASSERT_TRUE(WriteSens(dir.File("s.sens"), *tum, write_options).ok());
  StatusOr<std::unique_ptr<SequenceReader>> sens =
      OpenSequence(dir.File("s.sens"));
  ASSERT_TRUE(sens.ok());
  for (const SequenceReader* reader : {tum.get(), sens->get()}) {
    std::vector<int> blue(60, -1);
    ParallelFor(0, 60, 4, [&](int64_t i) {
      StatusOr<RgbdFrame> frame = reader->ReadFrame(static_cast<int>(i % 3));
      if (frame.ok()) blue[i] = frame->color.at<cv::Vec3b>(0, 0)[0];
    });
    for (int i = 0; i < 60; ++i) EXPECT_EQ(blue[i], i % 3) << i;
  }
}

TEST(Sens, TruncatedFileNamesTheByteOffset) {
  ScopedTempDir dir;
  std::unique_ptr<SequenceReader> tum = OpenTumFixture(dir.File("tum"));
  const std::string path = dir.File("scene.sens");
  ASSERT_TRUE(WriteSens(path, *tum).ok());
  StatusOr<std::string> bytes = ReadFileToString(path);
  ASSERT_TRUE(bytes.ok());
  const size_t cut = bytes->size() - 40;
  WriteTextFile(dir.File("cut.sens"), bytes->substr(0, cut));
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.File("cut.sens"));
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), StatusCode::kDataError);
  EXPECT_NE(reader.status().message().find("truncated at byte offset " +
                                           std::to_string(cut)),
            std::string::npos)
      << reader.status().message();
  EXPECT_NE(reader.status().message().find("frame 2 of 3"), std::string::npos)
      << reader.status().message();

  WriteTextFile(dir.File("header.sens"), bytes->substr(0, 30));
  reader = OpenSequence(dir.File("header.sens"));
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find("truncated at byte offset 30"),
            std::string::npos)
      << reader.status().message();

  // A wrong version.
  std::string wrong = *bytes;
  wrong[0] = 7;
  WriteTextFile(dir.File("v7.sens"), wrong);
  reader = OpenSequence(dir.File("v7.sens"));
  ASSERT_FALSE(reader.ok());
  EXPECT_NE(reader.status().message().find(".sens version 7"),
            std::string::npos);
}

TEST(Sens, CorruptDepthDataIsReportedOnRead) {
  ScopedTempDir dir;
  std::unique_ptr<SequenceReader> tum = OpenTumFixture(dir.File("tum"));
  const std::string path = dir.File("scene.sens");
  ASSERT_TRUE(WriteSens(path, *tum).ok());
  StatusOr<std::string> bytes = ReadFileToString(path);
  ASSERT_TRUE(bytes.ok());
  // The last frame's depth data ends 8 bytes before the end (IMU count).
  std::string corrupt = *bytes;
  for (size_t i = corrupt.size() - 20; i < corrupt.size() - 8; ++i) {
    corrupt[i] = static_cast<char>(0x5a);
  }
  WriteTextFile(path, corrupt);
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(2);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("frame 2 depth"), std::string::npos)
      << frame.status().message();
  EXPECT_NE(frame.status().message().find("zlib"), std::string::npos);
  EXPECT_TRUE((*reader)->ReadFrame(0).ok());
}

TEST(Sens, HugeDepthSizeInTheHeaderIsRejectedBeforeAllocating) {
  ScopedTempDir dir;
  std::unique_ptr<SequenceReader> tum = OpenTumFixture(dir.File("tum"));
  const std::string path = dir.File("scene.sens");
  ASSERT_TRUE(WriteSens(path, *tum).ok());
  StatusOr<std::string> bytes = ReadFileToString(path);
  ASSERT_TRUE(bytes.ok());
  // Depth width and height follow version, name ("bundlekit"), 4 matrices,
  // 2 compression ints and the colour size: 100000 x 100000 would be 20 GB.
  std::string corrupt = *bytes;
  const uint32_t huge = 100000;
  const size_t offset = 4 + 8 + 9 + 4 * 64 + 2 * 4 + 2 * 4;
  std::memcpy(&corrupt[offset], &huge, 4);
  std::memcpy(&corrupt[offset + 4], &huge, 4);
  WriteTextFile(path, corrupt);
  StatusOr<std::unique_ptr<SequenceReader>> reader = OpenSequence(path);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(0);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("cannot hold 20000000000 bytes"),
            std::string::npos)
      << frame.status().message();
}

// Appends the bytes of a POD to `out`.
template <typename T>
void Put(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(value));
}

void PutMatrix(std::string* out, const std::array<float, 16>& m) {
  for (float v : m) Put(out, v);
}

// A ScanNet-like file by hand: 4x2 raw RGB colour, 2x1 raw depth (colour
// twice the depth size), no poses (-inf), zero timestamps.
std::string HandWrittenSens() {
  std::string bytes;
  Put(&bytes, uint32_t{4});
  Put(&bytes, uint64_t{4});
  bytes += "test";
  const std::array<float, 16> color_k = {20, 0, 1.5, 0, 0, 20, 0.5, 0,
                                         0,  0, 1,   0, 0, 0,  0,   1};
  const std::array<float, 16> depth_k = {10, 0, 0.5, 0, 0, 10, 0.25, 0,
                                         0,  0, 1,   0, 0, 0,  0,    1};
  const std::array<float, 16> identity = {1, 0, 0, 0, 0, 1, 0, 0,
                                          0, 0, 1, 0, 0, 0, 0, 1};
  PutMatrix(&bytes, color_k);
  PutMatrix(&bytes, identity);
  PutMatrix(&bytes, depth_k);
  PutMatrix(&bytes, identity);
  Put(&bytes, int32_t{0});  // raw colour
  Put(&bytes, int32_t{0});  // raw depth
  Put(&bytes, uint32_t{4});
  Put(&bytes, uint32_t{2});
  Put(&bytes, uint32_t{2});
  Put(&bytes, uint32_t{1});
  Put(&bytes, 1000.0f);
  Put(&bytes, uint64_t{2});
  std::array<float, 16> no_pose;
  no_pose.fill(-std::numeric_limits<float>::infinity());
  for (int frame = 0; frame < 2; ++frame) {
    PutMatrix(&bytes, no_pose);
    Put(&bytes, uint64_t{0});
    Put(&bytes, uint64_t{0});
    Put(&bytes, uint64_t{4 * 2 * 3});
    Put(&bytes, uint64_t{2 * 1 * 2});
    for (int i = 0; i < 8; ++i) {  // RGB = (200, 100, 10 * frame)
      bytes += static_cast<char>(200);
      bytes += static_cast<char>(100);
      bytes += static_cast<char>(10 * frame);
    }
    Put(&bytes, uint16_t{1500});
    Put(&bytes, uint16_t{0});
  }
  return bytes;
}

TEST(Sens, RawDataAndColourLargerThanDepth) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("scan.sens"), HandWrittenSens());
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.File("scan.sens"));
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  const SequenceInfo& info = (*reader)->info();
  // Depth intrinsics, colour resized to the depth size.
  EXPECT_EQ(info.camera.width, 2);
  EXPECT_EQ(info.camera.height, 1);
  EXPECT_EQ(info.camera.fx, 10.0);
  EXPECT_NE(info.camera_reason.find("resized to the depth size 2x1"),
            std::string::npos)
      << info.camera_reason;
  EXPECT_EQ(info.num_gt_missing, 2);
  EXPECT_NEAR((*reader)->Frame(1).timestamp, 1.0 / 30.0, 1e-12);
  EXPECT_NE(info.timestamp_source.find("30 Hz"), std::string::npos);
  StatusOr<RgbdFrame> frame = (*reader)->ReadFrame(1);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_EQ(frame->color.size(), cv::Size(2, 1));
  EXPECT_EQ(frame->color.at<cv::Vec3b>(0, 1), cv::Vec3b(10, 100, 200));  // BGR
  EXPECT_FLOAT_EQ(frame->depth.at<float>(0, 0), 1.5f);
  EXPECT_EQ(frame->depth.at<float>(0, 1), 0.0f);
}

TEST(Sens, WriterRejectsBadOptionsAndDistortion) {
  SensWriteOptions options;
  options.jpeg_quality = 0;
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(error, "sens.jpeg_quality = 0; must be in [1, 100]");
  options = SensWriteOptions();
  options.color_compression = "webp";
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_NE(error.find("sens.color_compression"), std::string::npos);

  ScopedTempDir dir;
  testing::WritePng(dir.File("rgb/1.png"), testing::FixtureColor(0));
  testing::WritePng(dir.File("depth/1.png"), testing::FixtureRawDepth(9));
  WriteTextFile(dir.File("rgb.txt"), "1 rgb/1.png\n");
  WriteTextFile(dir.File("depth.txt"), "1 depth/1.png\n");
  SequenceOptions sequence_options;
  sequence_options.camera = "tum_fr1";  // has distortion
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(dir.path(), sequence_options);
  ASSERT_TRUE(reader.ok());
  Status status = WriteSens(dir.File("x.sens"), **reader);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("sens.drop_distortion"), std::string::npos);
}

}  // namespace
}  // namespace bundle
