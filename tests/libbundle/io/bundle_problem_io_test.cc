#include "libbundle/io/bundle_problem_io.h"

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/util/byte_io.h"
#include "tests/testing/synthetic_bundle.h"
#include "tests/testing/testing.h"

namespace bundle {
namespace {

testing::SyntheticBundle SmallDenseBundle() {
  testing::SyntheticBundleOptions synth;
  synth.num_poses = 4;
  synth.points_per_pair = 5;
  synth.dense = true;
  synth.dense_width = 20;
  synth.dense_height = 15;
  synth.outlier_fraction = 0.2;
  return testing::MakeSyntheticBundle(synth);
}

TEST(BundleProblemIo, FileRoundTripIsBitExact) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  BundleProblem& problem = bundle.problem;
  problem.terms().depth_loss = {LossType::kHuber, 0.05};
  problem.terms().color_weight = 0.25;
  problem.terms().dense_pixel_stride = 2;
  problem.terms().sparse_noise_aware = true;
  problem.terms().sparse_noise.axial_sigma_at_1m = 0.003;
  problem.terms().normalize_terms = true;
  problem.SetConstant(2, true);
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteBundleProblem(dir.File("problem.bin"), problem).ok());
  StatusOr<BundleProblem> read = ReadBundleProblem(dir.File("problem.bin"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(SerializeBundleProblem(*read), SerializeBundleProblem(problem));
  EXPECT_EQ(read->NumPoses(), problem.NumPoses());
  EXPECT_TRUE(read->IsConstant(0));
  EXPECT_TRUE(read->IsConstant(2));
  EXPECT_FALSE(read->IsConstant(1));
  EXPECT_EQ(read->sparse().size(), problem.sparse().size());
  EXPECT_EQ(read->terms().depth_loss.type, LossType::kHuber);
  EXPECT_EQ(read->terms().color_weight, 0.25);
  EXPECT_TRUE(read->terms().sparse_noise_aware);
  EXPECT_EQ(read->terms().sparse_noise.axial_sigma_at_1m, 0.003);
  EXPECT_TRUE(read->terms().normalize_terms);
  // NaN gradients on the border survive bit for bit.
  const DenseFrame& a = problem.dense_frames()[1];
  const DenseFrame& b = read->dense_frames()[1];
  ASSERT_EQ(a.gradient_u.size(), b.gradient_u.size());
  EXPECT_EQ(std::memcmp(a.gradient_u.data(), b.gradient_u.data(),
                        4 * a.gradient_u.size()),
            0);
  for (int i = 0; i < problem.NumPoses(); ++i) {
    EXPECT_EQ(read->pose(i).translation(), problem.pose(i).translation());
  }
  // The same costs from the read problem.
  BundleProblem::Linearization x;
  BundleProblem::Linearization y;
  ASSERT_TRUE(problem.Linearize(1, &x));
  ASSERT_TRUE(read->Linearize(1, &y));
  EXPECT_EQ(x.cost, y.cost);
}

TEST(BundleProblemIo, TruncatedOrCorruptFilesFailWithTheOffset) {
  testing::SyntheticBundle bundle = SmallDenseBundle();
  const std::string bytes = SerializeBundleProblem(bundle.problem);
  for (size_t cut : {size_t{0}, size_t{5}, size_t{12}, size_t{100},
                     bytes.size() / 2, bytes.size() - 1}) {
    StatusOr<BundleProblem> read =
        DeserializeBundleProblem(bytes.substr(0, cut), "cut.bin");
    ASSERT_FALSE(read.ok()) << cut;
    EXPECT_EQ(read.status().code(), StatusCode::kDataError);
    if (cut >= 8) {
      EXPECT_NE(read.status().message().find("byte offset"), std::string::npos)
          << read.status().message();
    }
  }
  std::string wrong = bytes;
  wrong[0] = 'X';
  EXPECT_NE(DeserializeBundleProblem(wrong, "x.bin")
                .status()
                .message()
                .find("not a bundle problem"),
            std::string::npos);
  std::string trailing = bytes + "!";
  EXPECT_FALSE(DeserializeBundleProblem(trailing, "t.bin").ok());
  // A pose index out of range is caught by Validate.
  testing::SyntheticBundle bad = SmallDenseBundle();
  bad.problem.sparse()[0].frame_j = 99;
  StatusOr<BundleProblem> read =
      DeserializeBundleProblem(SerializeBundleProblem(bad.problem), "bad.bin");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("sparse correspondence 0"),
            std::string::npos);
}

// A version 1 or 2 file (written field by field as the header lists them):
// the later fields take their defaults and the colour term is the gradient
// magnitude, without gain.
std::string OldVersionFile(uint32_t version) {
  ByteWriter w;
  w.Bytes("BNDLPROB", 8);
  w.Le<uint32_t>(version);
  w.Le<uint32_t>(2);  // poses
  for (int i = 0; i < 2; ++i) {
    for (double v : {0.0, 0.0, 0.0, 1.0, 0.5 * i, 0.0, 0.0}) w.F64(v);
    w.Le<uint8_t>(i == 0 ? 1 : 0);
  }
  for (double weight : {1.0, 2.0, 0.5}) w.F64(weight);
  for (uint32_t loss : {0u, 1u, 2u}) {
    w.Le<uint32_t>(loss);
    w.F64(0.1 * (loss + 1));
  }
  for (double v : {0.2, 0.8, 0.1}) w.F64(v);  // dense gating
  w.Le<int32_t>(3);                           // dense_pixel_stride
  if (version >= 2) {
    w.Le<uint8_t>(1);  // sparse_noise_aware
    for (double v : {0.004, 0.002, 0.001}) w.F64(v);
    w.Le<uint8_t>(1);  // normalize_terms
  }
  w.Le<uint64_t>(1);  // sparse
  w.Le<int32_t>(0);
  w.Le<int32_t>(1);
  for (double v : {0.1, 0.2, 1.5, 0.3, 0.2, 1.4}) w.F64(v);
  w.Le<uint32_t>(0);  // dense frames
  w.Le<uint64_t>(0);  // dense pairs
  w.Bytes("END.", 4);
  return w.Take();
}

TEST(BundleProblemIo, ReadsVersionsOneAndTwo) {
  for (uint32_t version : {1u, 2u}) {
    StatusOr<BundleProblem> read =
        DeserializeBundleProblem(OldVersionFile(version), "old.bin");
    ASSERT_TRUE(read.ok()) << version << ": " << read.status().ToString();
    EXPECT_EQ(read->NumPoses(), 2);
    EXPECT_TRUE(read->IsConstant(0));
    EXPECT_FALSE(read->IsConstant(1));
    EXPECT_EQ(read->pose(1).translation().x(), 0.5);
    const BundleTermOptions& terms = read->terms();
    EXPECT_EQ(terms.depth_weight, 2.0);
    EXPECT_EQ(terms.color_loss.type, LossType::kCauchy);
    EXPECT_EQ(terms.dense_pixel_stride, 3);
    EXPECT_EQ(terms.dense.photometric_signal,
              PhotometricSignal::kGradientMagnitude);
    EXPECT_EQ(terms.sparse_noise_aware, version >= 2);
    EXPECT_EQ(terms.normalize_terms, version >= 2);
    ASSERT_EQ(read->sparse().size(), 1u);
    EXPECT_EQ(read->sparse()[0].point_in_cam_j.z(), 1.4);
  }
  StatusOr<BundleProblem> newer =
      DeserializeBundleProblem(OldVersionFile(4), "new.bin");
  ASSERT_FALSE(newer.ok());
  EXPECT_NE(newer.status().message().find("version 4 not supported"),
            std::string::npos)
      << newer.status().message();
}

}  // namespace
}  // namespace bundle
