// Bad input fed to the real bundlekit binary: every case must end with the
// documented exit code (2 bad usage/config, 1 bad data or failed run) and a
// message naming the file, line or key, and must leave the output folder as
// it was: the earlier run's files intact, no temp files.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "libbundle/io/sens_io.h"
#include "libbundle/io/sequence.h"
#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

constexpr int kWidth = 32;
constexpr int kHeight = 24;
constexpr int kFrames = 3;

// A copy of the small synthetic sequence to break, and an output folder with
// an earlier run in it.
class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    sequence_ = dir_.File("seq");
    CopyFolder(SmallSequence(kFrames, kWidth, kHeight), sequence_);
    outputs_ = std::make_unique<EarlierOutputs>(dir_.File("out"));
  }

  std::string Seq(const std::string& name) const {
    return sequence_ + "/" + name;
  }
  // The n-th "timestamp file" line of a list (0-based, comments skipped).
  std::string ListFile(const std::string& list, int n) const {
    std::ifstream in(Seq(list));
    std::string line;
    int k = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (k++ == n) return line.substr(line.find(' ') + 1);
    }
    return "";
  }
  // Runs reconstruct on the broken sequence with the sequence's camera.
  // The dense cache must fit the 32x24 images. Not --quiet: invalid frames
  // are reported on stderr.
  CommandResult Reconstruct(const std::string& extra = "") const {
    return RunBundlekit("reconstruct " + Quote(sequence_) + " --out " +
                        Quote(outputs_->dir()) + " --camera " +
                        Quote(Seq("camera.yaml")) +
                        " --set frames.dense.width=16"
                        " --set frames.dense.height=12 " +
                        extra);
  }
  // The failure contract: exit code, every part of the message, earlier
  // outputs intact, nothing left over.
  void ExpectRejected(const CommandResult& run, int exit_code,
                      const std::vector<std::string>& parts) const {
    EXPECT_EQ(run.exit_code, exit_code) << run.output;
    for (const std::string& part : parts) {
      EXPECT_TRUE(Contains(run.output, part))
          << "message lacks '" << part << "': " << run.output;
    }
    EXPECT_EQ(outputs_->Changed(), std::vector<std::string>{});
    EXPECT_EQ(outputs_->Leftovers(), std::vector<std::string>{});
  }

  ScopedTempDir dir_;
  std::string sequence_;
  std::unique_ptr<EarlierOutputs> outputs_;
};

// --- the sequence itself ---------------------------------------------------

TEST_F(BadInput, MissingFolder) {
  sequence_ = dir_.File("no_such_folder");
  ExpectRejected(Reconstruct(), 1, {"no_such_folder", "does not exist"});
}

TEST_F(BadInput, FolderOfNoKnownFormat) {
  sequence_ = dir_.File("empty");
  std::filesystem::create_directories(sequence_);
  WriteSmallCamera(Seq("camera.yaml"), kWidth, kHeight);
  ExpectRejected(Reconstruct(), 1, {"empty"});
}

TEST_F(BadInput, EmptyList) {
  WriteTextFile(Seq("rgb.txt"), "# colour images\n# timestamp filename\n");
  ExpectRejected(Reconstruct(), 1, {"rgb.txt", "empty list"});
}

TEST_F(BadInput, UnsortedTimestamps) {
  WriteTextFile(Seq("depth.txt"), "2.0 " + ListFile("depth.txt", 1) + "\n1.0 " +
                                      ListFile("depth.txt", 0) + "\n");
  ExpectRejected(Reconstruct(), 1,
                 {"depth.txt:2:", "before the previous one", "sorted"});
}

TEST_F(BadInput, DuplicateTimestamps) {
  WriteTextFile(Seq("rgb.txt"), "1.0 " + ListFile("rgb.txt", 0) + "\n1.0 " +
                                    ListFile("rgb.txt", 1) + "\n");
  ExpectRejected(Reconstruct(), 1,
                 {"rgb.txt:2:", "duplicate timestamp", "line 1"});
}

TEST_F(BadInput, ListLineWithWrongArity) {
  WriteTextFile(Seq("rgb.txt"), "1.0 " + ListFile("rgb.txt", 0) + " extra\n");
  ExpectRejected(Reconstruct(), 1, {"rgb.txt:1:", "got 3 fields"});
}

TEST_F(BadInput, GroundTruthWithNaN) {
  std::string gt = ReadFile(Seq("groundtruth.txt"));
  gt += "99.0 nan 0 0 0 0 0 1\n";
  WriteTextFile(Seq("groundtruth.txt"), gt);
  ExpectRejected(Reconstruct(), 1, {"groundtruth.txt:", "nan"});
}

TEST_F(BadInput, GroundTruthWithWrongArity) {
  WriteTextFile(Seq("groundtruth.txt"), "1.0 0 0 0 0 0 1\n");
  ExpectRejected(Reconstruct(), 1, {"groundtruth.txt:1:", "7"});
}

TEST_F(BadInput, GroundTruthFileGivenToEvalWithBadLine) {
  WriteTextFile(dir_.File("est.txt"), "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0\n");
  const CommandResult run =
      RunBundlekit("eval --gt " + Quote(Seq("groundtruth.txt")) + " --est " +
                   Quote(dir_.File("est.txt")));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "est.txt:2:")) << run.output;
}

// Image errors are per frame: the frame is reported with its file and marked
// invalid in trajectory.txt, the run goes on with the others.
void ExpectFrameReported(const CommandResult& run, const std::string& file,
                         const std::string& why, const std::string& out) {
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "frame 1 invalid")) << run.output;
  EXPECT_TRUE(Contains(run.output, file)) << run.output;
  EXPECT_TRUE(Contains(run.output, why)) << run.output;
  const std::string trajectory = ReadFile(out + "/trajectory.txt");
  EXPECT_TRUE(Contains(trajectory, " invalid")) << trajectory;
}

TEST_F(BadInput, MissingImageFile) {
  const std::string file = ListFile("rgb.txt", 1);
  std::filesystem::remove(Seq(file));
  const CommandResult run = Reconstruct();
  ExpectFrameReported(run, file, "", outputs_->dir());
  EXPECT_EQ(outputs_->Leftovers(), std::vector<std::string>{});
}

TEST_F(BadInput, CorruptPng) {
  const std::string file = ListFile("rgb.txt", 1);
  WriteTextFile(Seq(file), "\x89PNG\r\n\x1a\nthis is not a png at all");
  ExpectFrameReported(Reconstruct(), file, "", outputs_->dir());
}

TEST_F(BadInput, TruncatedPng) {
  const std::string file = ListFile("depth.txt", 1);
  const std::string png = ReadFile(Seq(file));
  WriteTextFile(Seq(file), png.substr(0, png.size() / 2));
  ExpectFrameReported(Reconstruct(), file, "truncated", outputs_->dir());
}

TEST_F(BadInput, TruncatedJpeg) {
  const std::string file = ListFile("rgb.txt", 1);
  const cv::Mat color = cv::imread(Seq(file), cv::IMREAD_COLOR);
  ASSERT_FALSE(color.empty());
  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", color, jpeg));
  const std::string jpg_name = file.substr(0, file.size() - 4) + ".jpg";
  WriteTextFile(Seq(jpg_name),
                std::string(jpeg.begin(), jpeg.begin() + jpeg.size() * 2 / 3));
  std::string list = ReadFile(Seq("rgb.txt"));
  list.replace(list.find(file), file.size(), jpg_name);
  WriteTextFile(Seq("rgb.txt"), list);
  ExpectFrameReported(Reconstruct(), jpg_name, "truncated", outputs_->dir());
}

TEST_F(BadInput, EightBitDepth) {
  const std::string file = ListFile("depth.txt", 1);
  ASSERT_TRUE(cv::imwrite(Seq(file),
                          cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(100))));
  ExpectFrameReported(Reconstruct(), file, "8-bit", outputs_->dir());
}

TEST_F(BadInput, WrongSizeDepth) {
  const std::string file = ListFile("depth.txt", 1);
  ASSERT_TRUE(cv::imwrite(
      Seq(file), cv::Mat(kHeight / 2, kWidth / 2, CV_16UC1, cv::Scalar(5000))));
  ExpectFrameReported(Reconstruct(), file, "16x12", outputs_->dir());
}

TEST_F(BadInput, TruncatedSens) {
  SequenceOptions options;
  options.camera = Seq("camera.yaml");
  StatusOr<std::unique_ptr<SequenceReader>> reader =
      OpenSequence(sequence_, options);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  const std::string sens = dir_.File("scene.sens");
  SensWriteOptions write;
  write.color_compression = "png";
  ASSERT_TRUE(WriteSens(sens, **reader, write).ok());
  const std::string bytes = ReadFile(sens);
  WriteTextFile(sens, bytes.substr(0, bytes.size() - 100));
  const CommandResult run =
      RunBundlekit("reconstruct " + Quote(sens) + " --out " +
                   Quote(outputs_->dir()) + " --quiet");
  ExpectRejected(run, 1, {"scene.sens", "byte"});
}

// Every frame failing is a failed run: exit 1 with the reasons, no output.
TEST_F(BadInput, DenseCacheLargerThanTheImages) {
  ExpectRejected(
      Reconstruct("--set frames.dense.width=80 --set frames.dense.height=60"),
      1,
      {"no frame got a pose (3 frames); frame 0:",
       "frames.dense.width x height = 80x60", "nothing was written"});
}

// --- configuration and command line (exit code 2) --------------------------

TEST_F(BadInput, ConfigWithUnknownKey) {
  WriteTextFile(dir_.File("bad.yaml"), "tsdf:\n  voxel_sise: 0.01\n");
  ExpectRejected(Reconstruct("--config " + Quote(dir_.File("bad.yaml"))), 2,
                 {"tsdf.voxel_sise", "bad.yaml:2", "tsdf.voxel_size"});
}

TEST_F(BadInput, ConfigWithWrongType) {
  WriteTextFile(dir_.File("bad.yaml"), "tsdf:\n  voxel_size: fine\n");
  ExpectRejected(
      Reconstruct("--config " + Quote(dir_.File("bad.yaml"))), 2,
      {"tsdf.voxel_size", "expected a number", "fine", "bad.yaml:2"});
}

TEST_F(BadInput, ConfigWithSyntaxError) {
  WriteTextFile(dir_.File("bad.yaml"), "tsdf:\n  voxel_size: [0.01\n");
  ExpectRejected(Reconstruct("--config " + Quote(dir_.File("bad.yaml"))), 2,
                 {"bad.yaml"});
}

TEST_F(BadInput, MissingConfigFile) {
  ExpectRejected(Reconstruct("--config " + Quote(dir_.File("none.yaml"))), 2,
                 {"none.yaml"});
}

TEST_F(BadInput, NegativeVoxelSize) {
  ExpectRejected(Reconstruct("--set tsdf.voxel_size=-1"), 2,
                 {"tsdf.voxel_size = -1", "must be > 0"});
}

TEST_F(BadInput, ChunkSizeZero) {
  ExpectRejected(Reconstruct("--set bundling.chunk_size=0"), 2,
                 {"bundling.chunk_size = 0"});
}

TEST_F(BadInput, OverrideWithoutValue) {
  ExpectRejected(Reconstruct("--set tsdf.voxel_size"), 2,
                 {"tsdf.voxel_size", "key=value"});
}

TEST_F(BadInput, UnknownFormatAndCamera) {
  ExpectRejected(Reconstruct("--format kinect"), 2, {"kinect", "tum"});
  ExpectRejected(
      RunBundlekit("reconstruct " + Quote(sequence_) + " --out " +
                   Quote(outputs_->dir()) + " --camera no_such_camera --quiet"),
      2, {"no_such_camera"});
}

// reconstruct and compare take the shared sequence options
// (apps/sequence_options.h), checked as every command checks them.
TEST_F(BadInput, SharedSequenceOptions) {
  ExpectRejected(Reconstruct("--depth-scale -5"), 2, {"--depth-scale"});
  ExpectRejected(Reconstruct("--groundtruth no_such_gt.txt"), 2,
                 {"--groundtruth", "no_such_gt.txt"});
  ExpectRejected(Reconstruct("--associations no_such_assoc.txt"), 2,
                 {"--associations", "no_such_assoc.txt"});
  ExpectRejected(RunBundlekit("compare " + Quote(sequence_) +
                              " solvers/gn_pcg.yaml --depth-scale -5 --out " +
                              Quote(outputs_->dir())),
                 2, {"--depth-scale"});
}

}  // namespace
}  // namespace testing
}  // namespace bundle

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PATH_TO_BUNDLEKIT\n", argv[0]);
    return 2;
  }
  return RUN_ALL_TESTS();
}
