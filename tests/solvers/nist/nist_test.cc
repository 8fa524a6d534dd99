#include "solvers/nist/nist.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/testing/testing.h"

#ifndef BUNDLE_SOURCE_DIR
#error "BUNDLE_SOURCE_DIR must point at the repository"
#endif

namespace bundle {
namespace {

// A small StRD-format file with a known answer: y = b1 * exp(-b2 * x) with
// exact data, so the certified values are the generating ones. Data on lines
// 61 to 80 as the header says; `num_rows` < 20 leaves the file short.
std::string TinyNistFile(int num_rows = 20) {
  std::vector<std::string> lines(60);
  auto set = [&](int line, const std::string& text) { lines[line - 1] = text; };
  set(1, "NIST/ITL StRD");
  set(2, "Dataset Name:  Tiny  (Tiny.dat)");
  set(4, "File Format:   ASCII");
  set(5, "               Starting Values   (lines 41 to 42)");
  set(6, "               Data              (lines 61 to 80)");
  set(31, "Model:         Exponential Class");
  set(32, "               2 Parameters (b1 and b2)");
  set(34, "               y = b1*exp[-b2*x]");
  set(35, "                   +  e");
  set(38, "          Starting values                  Certified Values");
  set(40,
      "        Start 1     Start 2           Parameter     Standard "
      "Deviation");
  set(41, "  b1 =    1.0        4.0          3.0000000000E+00  1.0E-01");
  set(42, "  b2 =    0.1        0.4          2.5000000000E-01  1.0E-02");
  set(44, "Residual Sum of Squares:                    0.0000000000E+00");
  set(60, "Data:   y          x");
  for (int i = 0; i < num_rows; ++i) {
    const double x = 0.5 * i;
    char buffer[128];
    std::snprintf(buffer, sizeof(buffer), "  %.17g  %.17g",
                  3.0 * std::exp(-0.25 * x), x);
    lines.push_back(buffer);
  }
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

TEST(Nist, ParsesAndSolvesATinyProblemWithEverySolver) {
  testing::ScopedTempDir dir;
  testing::WriteTextFile(dir.File("Tiny.dat"), TinyNistFile());
  auto problem = ReadNistProblem(dir.File("Tiny.dat"));
  ASSERT_TRUE(problem.ok()) << problem.status().ToString();
  EXPECT_EQ(problem->name, "Tiny");
  EXPECT_EQ(problem->parameter_names.size(), 2u);
  EXPECT_EQ(problem->data.size(), 20u);
  EXPECT_EQ(problem->model_text, "y = b1*exp[-b2*x] +  e");
  for (SolverType type :
       {SolverType::kLevenbergMarquardt, SolverType::kGaussNewton,
        SolverType::kLbfgs, SolverType::kCeres}) {
    for (int start : {1, 2}) {
      const NistFit fit =
          FitNistProblem(*problem, start, NistSolverOptions(type));
      EXPECT_TRUE(fit.solved)
          << SolverTypeName(type) << " start " << start << " LRE "
          << fit.min_lre << " " << fit.summary.BriefReport();
      EXPECT_LT(fit.rss, 1e-12);
    }
  }
}

TEST(Nist, MalformedFilesGiveLineNumbers) {
  testing::ScopedTempDir dir;
  // Fewer data rows than the header promises: the first missing line fails.
  std::string text = TinyNistFile(19);
  testing::WriteTextFile(dir.File("Short.dat"), text);
  auto problem = ReadNistProblem(dir.File("Short.dat"));
  ASSERT_FALSE(problem.ok());
  EXPECT_NE(problem.status().message().find("Short.dat:80"), std::string::npos)
      << problem.status().message();
  // A non-number in the data.
  text = TinyNistFile();
  text.replace(text.rfind("  "), 2, " x");
  testing::WriteTextFile(dir.File("Bad.dat"), text);
  problem = ReadNistProblem(dir.File("Bad.dat"));
  ASSERT_FALSE(problem.ok());
  EXPECT_NE(problem.status().message().find("Bad.dat:80"), std::string::npos)
      << problem.status().message();
}

TEST(Nist, LogRelativeError) {
  EXPECT_NEAR(LogRelativeError(1.0001, 1.0), 4.0, 1e-6);
  EXPECT_EQ(LogRelativeError(2.0, 2.0), 15.0);
  EXPECT_EQ(LogRelativeError(NAN, 2.0), 0.0);
}

// The StRD files in shared/data: hand-written LM must solve at least as many
// problem-starts as Ceres LM (DENSE_QR). Counts are recorded as test
// properties and printed.
TEST(Nist, SharedDataHandWrittenLmVersusCeres) {
  const std::string dir = testing::SharedDataPath("nist");
  if (dir.empty()) GTEST_SKIP() << "shared/data/nist not present";
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".dat") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  std::map<std::string, int> solved;
  int total = 0;
  for (const std::string& file : files) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok()) << problem.status().ToString();
    for (int start : {1, 2}) {
      ++total;
      for (SolverType type :
           {SolverType::kLevenbergMarquardt, SolverType::kGaussNewton,
            SolverType::kLbfgs, SolverType::kCeres}) {
        const NistFit fit =
            FitNistProblem(*problem, start, NistSolverOptions(type));
        if (fit.solved) ++solved[SolverTypeName(type)];
        std::printf("%-10s start %d %-20s LRE %5.2f iterations %5d\n",
                    problem->name.c_str(), start, SolverTypeName(type),
                    fit.min_lre, fit.summary.iterations);
      }
    }
  }
  for (const auto& [name, count] : solved) {
    std::printf("%s solved %d of %d\n", name.c_str(), count, total);
    ::testing::Test::RecordProperty(name + "_solved", count);
  }
  ::testing::Test::RecordProperty("problem_starts", total);
  EXPECT_GE(solved["levenberg_marquardt"], solved["ceres"]);
  EXPECT_GT(solved["levenberg_marquardt"], total / 2);
}

std::vector<std::string> NistFiles(const std::string& dir) {
  std::vector<std::string> files;
  if (dir.empty()) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".dat") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The StRD files written for these tests (tests/solvers/nist/data) and the
// shared ones.
std::vector<std::string> AllNistFiles() {
  std::vector<std::string> files =
      NistFiles(std::string(BUNDLE_SOURCE_DIR) + "/tests/solvers/nist/data");
  for (const std::string& f : NistFiles(testing::SharedDataPath("nist"))) {
    files.push_back(f);
  }
  return files;
}

// numeric (Ridders) = auto (jets) = symbolic Jacobians on every model, at
// both starts and the certified values, for every observation: to 1e-9 of
// the column's scale max(1, max_i |dr_i/db_a|).
TEST(Nist, NumericAutoAndSymbolicDerivativesAgree) {
  const std::vector<std::string> files = AllNistFiles();
  ASSERT_FALSE(files.empty());
  for (const std::string& file : files) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok()) << problem.status().ToString();
    const int n = static_cast<int>(problem->parameter_names.size());
    const int m = static_cast<int>(problem->data.size());
    double worst = 0.0;
    for (const std::vector<double>& point :
         {problem->starts[0], problem->starts[1], problem->certified_values}) {
      std::vector<std::vector<double>> J[3];
      const NistDerivatives kinds[3] = {NistDerivatives::kNumeric,
                                        NistDerivatives::kAutomatic,
                                        NistDerivatives::kSymbolic};
      for (int k = 0; k < 3; ++k) {
        J[k].assign(m, std::vector<double>(n));
        for (int i = 0; i < m; ++i) {
          double r = 0.0;
          ASSERT_TRUE(EvaluateNistResidual(*problem, i, point.data(), kinds[k],
                                           &r, J[k][i].data()));
        }
      }
      for (int a = 0; a < n; ++a) {
        double scale = 1.0;
        for (int i = 0; i < m; ++i) {
          scale = std::max(scale, std::abs(J[1][i][a]));
        }
        for (int i = 0; i < m; ++i) {
          for (int k : {0, 2}) {
            const double error = std::abs(J[k][i][a] - J[1][i][a]) / scale;
            worst = std::max(worst, error);
            ASSERT_LE(error, 1e-9)
                << problem->name << " " << NistDerivativesName(kinds[k])
                << " vs auto, observation " << i << " d/d"
                << problem->parameter_names[a] << ": " << J[k][i][a] << " vs "
                << J[1][i][a];
          }
        }
      }
    }
    std::printf("%-10s largest scaled difference to auto %.2e\n",
                problem->name.c_str(), worst);
  }
}

// The symbolic second derivatives against jets through the symbolic
// gradient (the first derivatives are checked against jets above), on every
// model at the certified values and both starts, every observation.
TEST(Nist, SymbolicHessianMatchesJetsOfTheSymbolicGradient) {
  using Jet = ceres::Jet<double, 9>;  // at most 9 parameters (ENSO)
  for (const std::string& file : AllNistFiles()) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok());
    const int n = static_cast<int>(problem->parameter_names.size());
    ASSERT_LE(n, 9);
    for (const std::vector<double>& b :
         {problem->starts[0], problem->starts[1], problem->certified_values}) {
      std::vector<Jet> jets(n);
      for (int c = 0; c < n; ++c) jets[c] = Jet(b[c], c);
      for (const std::vector<double>& row : problem->data) {
        for (int a = 0; a < n; ++a) {
          const Jet g =
              problem->model_gradient[a].Evaluate<Jet>(jets.data(), row.data());
          for (int c = 0; c < n; ++c) {
            const double exact = problem->model_hessian[a][c].Evaluate<double>(
                b.data(), row.data());
            ASSERT_NEAR(exact, g.v[c], 1e-12 * (1.0 + std::abs(g.v[c])))
                << problem->name << " d2m/d" << problem->parameter_names[a]
                << " d" << problem->parameter_names[c];
          }
        }
      }
    }
  }
}

// The default Levenberg-Marquardt (one set of options for every file) solves
// every start of the StRD files written for the tests, and at least as many
// as Ceres LM: MGH10 start 1 needs the jacobi scaling (Marquardt's
// diag(J^T J) gave 1000 steps without converging), BoxBOD start 1 the
// evaporation guard (Ceres LM stops on the b2 plateau there).
TEST(Nist, DefaultLmOnTheHigherDifficultyFiles) {
  const std::vector<std::string> files =
      NistFiles(std::string(BUNDLE_SOURCE_DIR) + "/tests/solvers/nist/data");
  ASSERT_GE(files.size(), 9u);
  int lm_solved = 0;
  int ceres_solved = 0;
  int total = 0;
  for (const std::string& file : files) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok()) << problem.status().ToString();
    for (int start : {1, 2}) {
      ++total;
      const NistFit lm = FitNistProblem(
          *problem, start, NistSolverOptions(SolverType::kLevenbergMarquardt));
      const NistFit ceres = FitNistProblem(
          *problem, start, NistSolverOptions(SolverType::kCeres));
      lm_solved += lm.solved ? 1 : 0;
      ceres_solved += ceres.solved ? 1 : 0;
      std::printf("%-10s start %d lm LRE %5.2f (%4d it)  ceres LRE %5.2f\n",
                  problem->name.c_str(), start, lm.min_lre,
                  lm.summary.iterations, ceres.min_lre);
      EXPECT_TRUE(lm.solved) << problem->name << " start " << start << " LRE "
                             << lm.min_lre << " " << lm.summary.BriefReport();
    }
  }
  std::printf("default lm solved %d of %d, ceres %d\n", lm_solved, total,
              ceres_solved);
  EXPECT_GE(lm_solved, ceres_solved);
}

// BoxBOD (y = b1 (1 - exp(-b2 x))) from start 1, b = (1, 1): b1's column
// is 1 - exp(-x) but b2's is b1 x exp(-x), small while b1 = 1, so the
// scaled step that finally passes the gain-ratio test (after four overflows
// towards negative b2) takes b2 to 84. There exp(-b2 x) < 1e-36: b2 no
// longer moves the residuals in double precision and LM stops on the plateau
// b1 = mean(y). The evaporation guard rejects that step; the next, more
// damped ones keep b2 below 21 and it comes back to 0.547.
TEST(Nist, EvaporationGuardSolvesBoxBodStart1) {
  auto problem = ReadNistProblem(std::string(BUNDLE_SOURCE_DIR) +
                                 "/tests/solvers/nist/data/BoxBOD.dat");
  ASSERT_TRUE(problem.ok()) << problem.status().ToString();
  SolverOptions options = NistSolverOptions(SolverType::kLevenbergMarquardt);
  ASSERT_TRUE(options.lm_reject_evaporating_steps);
  const NistFit guarded = FitNistProblem(*problem, 1, options);
  EXPECT_TRUE(guarded.solved) << guarded.summary.BriefReport();
  EXPECT_NE(guarded.summary.message.find("evaporated"), std::string::npos)
      << guarded.summary.message;
  options.lm_reject_evaporating_steps = false;
  const NistFit plain = FitNistProblem(*problem, 1, options);
  EXPECT_FALSE(plain.solved);
  EXPECT_GT(plain.parameters[1], 50.0) << "b2 no longer evaporates?";
  EXPECT_NEAR(plain.parameters[0], 172.5, 0.01) << "the mean of y";
}

// The guard only acts where a parameter evaporates: every other fit of every
// file is bit for bit the one without it.
TEST(Nist, EvaporationGuardChangesNoOtherFit) {
  int guarded = 0;
  for (const std::string& file : AllNistFiles()) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok()) << problem.status().ToString();
    for (int start : {1, 2}) {
      SolverOptions options =
          NistSolverOptions(SolverType::kLevenbergMarquardt);
      const NistFit on = FitNistProblem(*problem, start, options);
      options.lm_reject_evaporating_steps = false;
      const NistFit off = FitNistProblem(*problem, start, options);
      if (on.summary.message.find("evaporated") != std::string::npos) {
        ++guarded;
        EXPECT_FALSE(off.solved) << problem->name << " start " << start;
        continue;
      }
      EXPECT_EQ(on.parameters, off.parameters)
          << problem->name << " start " << start;
      EXPECT_EQ(on.summary.iterations, off.summary.iterations);
    }
  }
  EXPECT_EQ(guarded, 1) << "BoxBOD start 1 only";
}

// The nine files written for the tests (the StRD problems the shared set
// lacks) are the StRD problems: their certified values are the least-squares
// fit of their data (RSS to 9 digits, every parameter to LRE >= 6 from the
// certified start), so a mistyped data value cannot pass.
TEST(Nist, TestFilesReproduceTheirCertifiedFit) {
  const std::vector<std::string> files =
      NistFiles(std::string(BUNDLE_SOURCE_DIR) + "/tests/solvers/nist/data");
  ASSERT_GE(files.size(), 9u);
  for (const std::string& file : files) {
    auto problem = ReadNistProblem(file);
    ASSERT_TRUE(problem.ok()) << problem.status().ToString();
    NistProblem at_certified = *problem;
    at_certified.starts[0] = problem->certified_values;
    const NistFit fit = FitNistProblem(
        at_certified, 1, NistSolverOptions(SolverType::kLevenbergMarquardt));
    EXPECT_NEAR(fit.rss, problem->certified_rss, 1e-9 * problem->certified_rss)
        << problem->name;
    EXPECT_GE(fit.min_lre, 6.0) << problem->name;
  }
}

}  // namespace
}  // namespace bundle
