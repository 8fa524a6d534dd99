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
// The matching is libbundle/controllers/pair_matching_controller.h's (each
// frame's depth first moved to its colour time, as in the bundler).
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/front_end_config.h"
#include "apps/pipeline_config.h"
#include "apps/sequence_options.h"
#include "libbundle/controllers/pair_matching_controller.h"
#include "libbundle/io/config.h"
#include "libbundle/io/sequence.h"
#include "libbundle/util/file_util.h"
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

// Bad frames on stderr and skipped pairs on stdout, as they are found.
class MatchMessages : public PairMatchingObserver {
 public:
  void OnBadFrame(int index, const std::string& why) override {
    std::cerr << "bundlekit match: " << InvalidFrameLine(index, why) << "\n";
  }
  void OnSkippedPair(const SkippedPair& pair) override {
    std::cout << "pair " << pair.frame_i << "-" << pair.frame_j << ": skipped ("
              << pair.reason << ")\n";
  }
};

// DIR/pair_I_J/: correspondences.csv, pair.json, matches.png of pairs[k];
// a folder it created is removed again when a file fails.
Status WritePair(const PairMatchingResult& result, int k,
                 const SequenceReader& reader, const FrameOptions& options,
                 const std::string& out) {
  const PairCorrespondences& pair = result.pairs[k];
  const std::string dir = JoinPath(out, "pair_" + std::to_string(pair.frame_i) +
                                            "_" + std::to_string(pair.frame_j));
  const NewFolders pair_folder({dir});
  const Status written = [&]() -> Status {
    BUNDLE_RETURN_IF_ERROR(CreateDirectories(dir));
    BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
        JoinPath(dir, "correspondences.csv"), result.CorrespondencesCsv(k)));
    BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(
        JoinPath(dir, "pair.json"), result.PairJson(k).dump(2) + "\n"));
    StatusOr<std::string> png = MatchImagePng(result, k, reader, options);
    if (!png.ok()) return png.status();
    return WriteFileAtomically(JoinPath(dir, "matches.png"), *png);
  }();
  if (!written.ok()) pair_folder.Remove();
  return written;
}

Status RunMatch(const MatchArgs& args) {
  PairMatchingOptions options;
  BUNDLE_RETURN_IF_ERROR(LoadOptions(args, &options.front_end));
  options.num_threads = args.threads;
  options.strict = args.strict;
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
  MatchMessages messages;
  StatusOr<PairMatchingResult> result =
      PairMatchingController(options).Run(reader, *pairs, &messages);
  if (!result.ok()) return result.status();

  BUNDLE_RETURN_IF_ERROR(CreateDirectories(args.out));
  for (size_t k = 0; k < result->pairs.size(); ++k) {
    BUNDLE_RETURN_IF_ERROR(WritePair(*result, static_cast<int>(k), reader,
                                     options.front_end.frames, args.out));
    std::cout << result->PairLine(static_cast<int>(k)) << "\n";
  }
  BUNDLE_RETURN_IF_ERROR(WriteFileAtomically(JoinPath(args.out, "summary.csv"),
                                             result->SummaryCsv()));
  std::cout << result->NumAccepted() << " of "
            << result->pairs.size() + result->skipped.size()
            << " pairs accepted";
  if (!result->skipped.empty()) {
    std::cout << " (" << result->skipped.size() << " skipped for bad frames)";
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
