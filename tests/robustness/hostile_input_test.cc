// The cases of a hostile-input battery (issue 19) that crashed, hung or were
// silently accepted, fed to the real bundlekit binary: absurd thread counts,
// voxel sizes and memory, YAML alias bombs, folders where files belong, and
// option values that name nothing usable. Each ends with the documented exit
// code (2 bad usage or config, 1 failed run) and a message naming the
// option, key or file; a failed run leaves the earlier outputs as they were.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "libbundle/util/string_util.h"
#include "tests/robustness/robustness.h"

namespace bundle {
namespace testing {
namespace {

constexpr int kWidth = 32;
constexpr int kHeight = 24;
constexpr int kFrames = 3;

class HostileInput : public ::testing::Test {
 protected:
  void SetUp() override {
    sequence_ = dir_.File("seq");
    CopyFolder(SmallSequence(kFrames, kWidth, kHeight), sequence_);
    outputs_ = std::make_unique<EarlierOutputs>(dir_.File("out"));
  }

  std::string Seq(const std::string& name) const {
    return sequence_ + "/" + name;
  }
  std::string SequenceArgs() const {
    return Quote(sequence_) + " --camera " + Quote(Seq("camera.yaml"));
  }
  // reconstruct on the small sequence into the folder of an earlier run.
  CommandResult Reconstruct(const std::string& extra = "") const {
    return RunBundlekit("reconstruct " + SequenceArgs() + " --out " +
                        Quote(outputs_->dir()) +
                        " --set frames.dense.width=16"
                        " --set frames.dense.height=12 --quiet " +
                        extra);
  }
  CommandResult Track(const std::string& extra) const {
    return RunBundlekit("track " + SequenceArgs() + " --out " +
                        Quote(dir_.File("track")) + " --quiet " + extra);
  }
  CommandResult Match(const std::string& extra) const {
    return RunBundlekit("match " + SequenceArgs() + " --pairs 0,1 --out " +
                        Quote(dir_.File("match")) + " " + extra);
  }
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

// --- 1. thread counts --------------------------------------------------------

TEST_F(HostileInput, ThreadCountsOutOfRangeAreUsageErrors) {
  for (const char* threads : {"100000", "-1", "lots"}) {
    const std::string arg = std::string("--threads ") + threads;
    ExpectRejected(Reconstruct(arg), 2, {"--threads", "0 (all) or 1.."});
    ExpectRejected(Track(arg), 2, {"--threads"});
    ExpectRejected(Match(arg), 2, {"--threads"});
    ExpectRejected(RunBundlekit("compare synthetic solvers/gn_pcg.yaml " + arg),
                   2, {"--threads"});
    ExpectRejected(
        RunBundlekit("synth --out " + Quote(dir_.File("s")) + " " + arg), 2,
        {"--threads"});
  }
  EXPECT_FALSE(std::filesystem::exists(dir_.File("s")));
}

TEST_F(HostileInput, ThreadCountKeysOutOfRangeAreConfigErrors) {
  ExpectRejected(Reconstruct("--set bundling.num_threads=100000"), 2,
                 {"bundling.num_threads = 100000", "0 (all) or 1..",
                  "--set bundling.num_threads=100000"});
  ExpectRejected(Reconstruct("--set global.solver.num_threads=100000"), 2,
                 {"global.solver.num_threads = 100000"});
  ExpectRejected(Track("--set bundling.num_threads=-2"), 2,
                 {"bundling.num_threads"});
}

// --- 2. memory ---------------------------------------------------------------

// 0.5 mm voxels on these images need hundreds of MB: past a 20 MB budget the
// run stops in fusion, names the budget and the voxel size, and puts back
// the earlier run's trajectory it had replaced.
TEST_F(HostileInput, TsdfPastItsMemoryBudgetFailsTheRun) {
  ExpectRejected(
      Reconstruct("--set tsdf.voxel_size=0.0005 --set tsdf.max_memory_mb=20"),
      1,
      {"fusion of frame", "tsdf.voxel_size = 0.0005", "tsdf.max_memory_mb = 20",
       "restored"});
}

TEST_F(HostileInput, TsdfBudgetOfAFreshFolderLeavesNothing) {
  const std::string out = dir_.File("fresh");
  const CommandResult run = RunBundlekit(
      "reconstruct " + SequenceArgs() + " --out " + Quote(out) +
      " --set frames.dense.width=16 --set frames.dense.height=12 --quiet"
      " --set tsdf.voxel_size=0.0005 --set tsdf.max_memory_mb=20");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "nothing was written")) << run.output;
  EXPECT_EQ(ListFolder(out), std::vector<std::string>{});
}

TEST_F(HostileInput, NegativeMemoryBudgetIsAConfigError) {
  ExpectRejected(Reconstruct("--set tsdf.max_memory_mb=-1"), 2,
                 {"tsdf.max_memory_mb = -1"});
}

// --- 3. voxel size -----------------------------------------------------------

TEST_F(HostileInput, AbsurdlyFineVoxelsAreAConfigError) {
  ExpectRejected(Reconstruct("--set tsdf.voxel_size=1e-7"), 2,
                 {"tsdf.voxel_size = 1e-07", "tsdf.max_depth"});
  ExpectRejected(Track("--set tsdf.voxel_size=1e-6"), 2,
                 {"tsdf.voxel_size = 1e-06"});
}

// --- 4. YAML -----------------------------------------------------------------

TEST_F(HostileInput, YamlAliasesAreRefusedWithTheirLine) {
  // Three levels of a "billion laughs": harmless here, refused all the same
  // (nine levels of this expand to 10^9 keys on load).
  WriteTextFile(dir_.File("laughs.yaml"),
                "tsdf:\n"
                "  voxel_size: 0.01\n"
                "a: &a {x0: 1, x1: 1, x2: 1}\n"
                "b: &b {y0: *a, y1: *a, y2: *a}\n"
                "c: {z0: *b, z1: *b, z2: *b}\n");
  const std::string config = " --config " + Quote(dir_.File("laughs.yaml"));
  ExpectRejected(Reconstruct(config), 2, {"laughs.yaml:3:", "anchors"});
  ExpectRejected(Track(config), 2, {"laughs.yaml:3:", "anchors"});
  ExpectRejected(Match(config), 2, {"laughs.yaml:3:", "anchors"});
  ExpectRejected(Reconstruct("--set 'tsdf={a: &x 1, b: *x}'"), 2,
                 {"--set tsdf=", "anchors"});
}

TEST_F(HostileInput, ManyUnknownKeysAreCountedNotAllListed) {
  std::string yaml = "junk:\n";
  for (int i = 0; i < 50; ++i) {
    yaml += "  key_" + std::to_string(100 + i) + ": 1\n";
  }
  WriteTextFile(dir_.File("junk.yaml"), yaml);
  const CommandResult run =
      Reconstruct("--config " + Quote(dir_.File("junk.yaml")));
  ExpectRejected(run, 2, {"junk.key_100", "and 40 more unknown keys (50"});
  EXPECT_FALSE(Contains(run.output, "junk.key_149")) << run.output;
}

// --- 5. folders where files belong -------------------------------------------

TEST_F(HostileInput, FolderGivenAsAnOptionFileIsAUsageError) {
  const std::string folder = dir_.File("a_folder");
  std::filesystem::create_directories(folder);
  const std::string is_dir = "'" + folder + "' is a directory";
  ExpectRejected(Reconstruct("--config " + Quote(folder)), 2,
                 {"--config", is_dir});
  ExpectRejected(Track("--config " + Quote(folder)), 2, {is_dir});
  ExpectRejected(Match("--config " + Quote(folder)), 2, {is_dir});
  ExpectRejected(RunBundlekit("info " + Quote(sequence_) + " --groundtruth " +
                              Quote(folder)),
                 2, {"--groundtruth", is_dir});
  ExpectRejected(RunBundlekit("info " + Quote(sequence_) + " --associations " +
                              Quote(folder)),
                 2, {"--associations", is_dir});
  ExpectRejected(
      RunBundlekit("info " + Quote(sequence_) + " --camera " + Quote(folder)),
      2, {"camera", is_dir});
  const std::string gt = Quote(Seq("groundtruth.txt"));
  ExpectRejected(RunBundlekit("eval --gt " + Quote(folder) + " --est " + gt), 2,
                 {"--gt", is_dir});
  ExpectRejected(RunBundlekit("eval --gt " + gt + " --est " + Quote(folder)), 2,
                 {"--est", is_dir});
  ExpectRejected(RunBundlekit("eval --mesh " + Quote(folder) + " --gt-mesh " +
                              Quote(folder)),
                 2, {"--mesh", is_dir});
}

// An image entry of the sequence that is a folder is a bad frame (exit 1 for
// `info`, which reads frame 0; skipped and reported by reconstruct).
TEST_F(HostileInput, FolderGivenAsAnImageIsNamed) {
  const std::string image = sequence_ + "/rgb/folder.png";
  std::filesystem::create_directories(image);
  std::string list = ReadFile(Seq("rgb.txt"));
  const size_t first = list.find("rgb/");
  list.replace(first, list.find('\n', first) - first, "rgb/folder.png");
  WriteTextFile(Seq("rgb.txt"), list);
  const CommandResult run = RunBundlekit("info " + SequenceArgs());
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "'" + image + "' is a directory"))
      << run.output;
}

// --- 6. match checks the whole config ----------------------------------------

TEST_F(HostileInput, MatchRejectsWhatReconstructRejects) {
  ExpectRejected(Match("--set filter.min_surface_area=0.02"), 2,
                 {"unknown config key 'filter.min_surface_area'",
                  "did you mean 'filters.min_surface_area'"});
  ExpectRejected(Match("--set no_such.key=1"), 2,
                 {"unknown config key 'no_such.key'"});
  WriteTextFile(dir_.File("bad.yaml"), "tsdf:\n  voxel_size: -1\n");
  ExpectRejected(Match("--config " + Quote(dir_.File("bad.yaml"))), 2,
                 {"tsdf.voxel_size = -1"});
  EXPECT_FALSE(std::filesystem::exists(dir_.File("match")));
}

// --- 7. frame counts ---------------------------------------------------------

TEST_F(HostileInput, NegativeFrameCountsAreUsageErrors) {
  ExpectRejected(Reconstruct("--frames -5"), 2, {"--frames", ">= 0"});
  ExpectRejected(Track("--max-frames -3"), 2, {"--max-frames", ">= 0"});
  ExpectRejected(RunBundlekit("compare synthetic solvers/gn_pcg.yaml "
                              "--frames -1"),
                 2, {"--frames"});
}

// --- 8. a TUM folder missing one list ----------------------------------------

TEST_F(HostileInput, TumFolderWithoutDepthListIsNotRedwood) {
  std::filesystem::remove(Seq("depth.txt"));
  ExpectRejected(Reconstruct(), 1, {"rgb.txt present but depth.txt missing"});
  const CommandResult info = RunBundlekit("info " + SequenceArgs());
  EXPECT_EQ(info.exit_code, 1) << info.output;
  EXPECT_TRUE(Contains(info.output, "rgb.txt present but depth.txt missing"))
      << info.output;
  EXPECT_FALSE(Contains(info.output, "redwood")) << info.output;
}

// --- 9. info says why on stderr ----------------------------------------------

TEST_F(HostileInput, InfoOnMissingImagesSaysWhyOnStderr) {
  std::filesystem::remove_all(Seq("rgb"));
  const CommandResult stderr_only =
      RunCommand(Quote(BundlekitBinary()) + " info " + SequenceArgs() +
                 " 2>&1 >/dev/null");
  EXPECT_EQ(stderr_only.exit_code, 1) << stderr_only.output;
  EXPECT_TRUE(Contains(stderr_only.output, "bundlekit info:"))
      << stderr_only.output;
  EXPECT_TRUE(Contains(stderr_only.output, "does not exist"))
      << stderr_only.output;
}

// --- 10. help ----------------------------------------------------------------

TEST_F(HostileInput, HelpAndNoArgumentsListTheCommands) {
  const CommandResult help = RunBundlekit("help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  for (const char* command :
       {"reconstruct", "track", "match", "eval", "info"}) {
    EXPECT_TRUE(Contains(help.output, command)) << help.output;
  }
  const CommandResult none =
      RunCommand(Quote(BundlekitBinary()) + " 2>&1 >/dev/null");  // stderr only
  EXPECT_EQ(none.exit_code, 2) << none.output;
  for (const char* command :
       {"reconstruct", "track", "match", "eval", "info"}) {
    EXPECT_TRUE(Contains(none.output, command)) << none.output;
  }
}

// --- option values that name nothing usable: exit 2 --------------------------

TEST_F(HostileInput, MissingOptionFilesAreUsageErrors) {
  const std::string none = dir_.File("none.txt");
  ExpectRejected(RunBundlekit("reconstruct " + Quote(sequence_) + " --out " +
                              Quote(outputs_->dir()) + " --camera " +
                              Quote(dir_.File("none.yaml"))),
                 2, {"camera", "none.yaml' does not exist"});
  ExpectRejected(RunBundlekit("info " + Quote(sequence_) + " --groundtruth " +
                              Quote(none)),
                 2, {"--groundtruth", "does not exist"});
  ExpectRejected(RunBundlekit("info " + Quote(sequence_) + " --associations " +
                              Quote(none)),
                 2, {"--associations", "does not exist"});
  ExpectRejected(RunBundlekit("reconstruct " + SequenceArgs() + " --out ''"), 2,
                 {"--out", "must name a folder"});
  WriteTextFile(dir_.File("a_file"), "x\n");
  ExpectRejected(RunBundlekit("reconstruct " + SequenceArgs() + " --out " +
                              Quote(dir_.File("a_file"))),
                 2, {"--out", "is not a folder"});
}

// --- one bad-frame policy ----------------------------------------------------

// The colour image of frame 1 removed: every command skips the frame and
// says so; --strict fails the run and writes nothing.
class BadFramePolicy : public HostileInput {
 protected:
  void SetUp() override {
    HostileInput::SetUp();
    for (const auto& entry : std::filesystem::directory_iterator(Seq("rgb"))) {
      names_.push_back(entry.path().string());
    }
    std::sort(names_.begin(), names_.end());
    ASSERT_EQ(names_.size(), static_cast<size_t>(kFrames));
    std::filesystem::remove(names_[1]);
  }
  std::vector<std::string> names_;
};

TEST_F(BadFramePolicy, ReconstructSkipsOrWithStrictFails) {
  ExpectRejected(Reconstruct("--strict"), 1,
                 {names_[1], "--strict stops at the first bad frame"});
  // A shard run (--chunks) holds to the same policy.
  ExpectRejected(Reconstruct("--strict --chunks 0:1"), 1,
                 {names_[1], "--strict stops at the first bad frame",
                  "the shard was not written"});
}

TEST_F(BadFramePolicy, TrackSkipsOrWithStrictFails) {
  const CommandResult skipped = RunBundlekit(
      "track " + SequenceArgs() + " --out " + Quote(dir_.File("track")));
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_TRUE(Contains(skipped.output, "frame 1 invalid")) << skipped.output;
  EXPECT_FALSE(Contains(skipped.output, "invalid: frame 1:")) << skipped.output;
  EXPECT_TRUE(Contains(skipped.output, names_[1])) << skipped.output;
  const std::string trajectory = ReadFile(dir_.File("track/trajectory.txt"));
  EXPECT_TRUE(Contains(trajectory, " invalid")) << trajectory;
  EXPECT_TRUE(Contains(ReadFile(dir_.File("track/report.json")), names_[1]));

  const CommandResult strict = Track("--strict");
  EXPECT_EQ(strict.exit_code, 1) << strict.output;
  EXPECT_TRUE(Contains(strict.output, "--strict")) << strict.output;
}

TEST_F(BadFramePolicy, MatchSkipsThePairsOrWithStrictFails) {
  const std::string dense =
      " --set frames.dense.width=16 --set frames.dense.height=12";
  const CommandResult skipped =
      RunBundlekit("match " + SequenceArgs() + " --pairs chunk:0,2 --out " +
                   Quote(dir_.File("match")) + dense);
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_TRUE(Contains(skipped.output, "frame 1 invalid")) << skipped.output;
  EXPECT_FALSE(Contains(skipped.output, "invalid: frame 1:")) << skipped.output;
  EXPECT_TRUE(Contains(skipped.output, "2 skipped for bad frames"))
      << skipped.output;
  EXPECT_TRUE(Contains(ReadFile(dir_.File("match/summary.csv")), "bad_frame"));

  const CommandResult strict =
      RunBundlekit("match " + SequenceArgs() + " --pairs chunk:0,2 --out " +
                   Quote(dir_.File("strict")) + dense + " --strict");
  EXPECT_EQ(strict.exit_code, 1) << strict.output;
  EXPECT_TRUE(Contains(strict.output, "--strict")) << strict.output;
  EXPECT_FALSE(std::filesystem::exists(dir_.File("strict")));
}

// --- messages ----------------------------------------------------------------

TEST_F(HostileInput, ByteOrderMarkStartingAListIsSkipped) {
  WriteTextFile(Seq("rgb.txt"), "\xEF\xBB\xBF" + ReadFile(Seq("rgb.txt")));
  WriteTextFile(Seq("groundtruth.txt"),
                "\xEF\xBB\xBF" + ReadFile(Seq("groundtruth.txt")));
  const CommandResult run = RunBundlekit("info " + SequenceArgs());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "frames:        3")) << run.output;
  EXPECT_TRUE(Contains(run.output, "3/3 frames")) << run.output;
}

TEST_F(HostileInput, EvalOnTooFewPosesWarnsAndPrintsNumbersShort) {
  WriteTextFile(dir_.File("two.txt"),
                "1.0 0 0 0 0 0 0 1\n2.0 0.1 0 0 0 0 0 1\n");
  const CommandResult run =
      RunBundlekit("eval --gt " + Quote(dir_.File("two.txt")) + " --est " +
                   Quote(dir_.File("two.txt")) + " --max-difference 0.05");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Contains(run.output, "warning: only 2 matched pose"))
      << run.output;
  EXPECT_TRUE(Contains(run.output, "within 0.05 s")) << run.output;
  EXPECT_FALSE(Contains(run.output, "0.0500000")) << run.output;
}

// A last timestamp of 1e300: the time span is printed short, not as 300
// digits.
TEST_F(HostileInput, HugeTimestampsPrintShort) {
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    std::string text = ReadFile(Seq(list));
    const size_t last = text.rfind('\n', text.size() - 2) + 1;
    text.replace(last, text.find(' ', last) - last, "1e300");
    WriteTextFile(Seq(list), text);
  }
  const CommandResult run = RunBundlekit("info " + SequenceArgs());
  EXPECT_TRUE(Contains(run.output, "1e+300")) << run.output;
  for (const std::string& line : Split(run.output, '\n')) {
    EXPECT_LT(line.size(), 200u) << line;
  }
}

TEST_F(HostileInput, PlotIntoAMissingFolderIsNamedByItsOwnName) {
  const std::string gt = Quote(Seq("groundtruth.txt"));
  const std::string plot = dir_.File("no_such_folder/plot.svg");
  const CommandResult run = RunBundlekit("eval --gt " + gt + " --est " + gt +
                                         " --plot " + Quote(plot));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_TRUE(Contains(run.output, "cannot write " + plot)) << run.output;
  EXPECT_TRUE(Contains(run.output, "does not exist")) << run.output;
  EXPECT_FALSE(Contains(run.output, ".tmp.")) << run.output;
}

// Ceres logs a warning (dozens of lines) each time a NIST model overflows
// during a line search: counted and summarised by default, shown with
// --verbose.
TEST_F(HostileInput, SolverLibraryWarningsAreCountedNotPrinted) {
  const std::string nist = SharedDataPath("nist/MGH17.dat");
  if (nist.empty() || !std::filesystem::exists(nist)) {
    GTEST_SKIP() << "shared data nist/MGH17.dat not found";
  }
  const std::string command = "nist --solver ceres " + Quote(nist);
  const CommandResult quiet = RunBundlekit(command);
  EXPECT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_FALSE(Contains(quiet.output, "Error in evaluating")) << quiet.output;
  EXPECT_TRUE(Contains(quiet.output, "solver library warning(s)"))
      << quiet.output;
  EXPECT_TRUE(Contains(quiet.output, "--verbose shows them")) << quiet.output;
  const CommandResult verbose = RunBundlekit(command + " --verbose");
  EXPECT_EQ(verbose.exit_code, 0) << verbose.output;
  EXPECT_TRUE(Contains(verbose.output, "Error in evaluating"))
      << verbose.output;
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
