#include "libbundle/util/interrupt.h"

#include <signal.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "libbundle/util/progress.h"

namespace bundle {
namespace {

class InterruptTest : public ::testing::Test {
 protected:
  void TearDown() override { SetInterruptSignalForTesting(0); }
};

TEST_F(InterruptTest, SignalIsRecordedNotFatal) {
  InstallInterruptHandlers();
  InstallInterruptHandlers();  // idempotent
  EXPECT_EQ(InterruptSignal(), 0);
  EXPECT_TRUE(CheckInterrupt("during fusion").ok());
  ASSERT_EQ(::raise(SIGTERM), 0);  // would end the process without a handler
  EXPECT_EQ(InterruptSignal(), SIGTERM);
  const Status status = CheckInterrupt("during fusion");
  EXPECT_EQ(status.code(), StatusCode::kCancelled);
  EXPECT_EQ(status.message(), "interrupted by SIGTERM during fusion");
  EXPECT_EQ(ExitCodeFor(status), 1);
}

TEST_F(InterruptTest, SecondSignalEndsTheProcess) {
  EXPECT_EXIT(
      {
        InstallInterruptHandlers();
        ::raise(SIGINT);
        if (InterruptSignal() != SIGINT) std::_Exit(3);
        ::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "");
}

TEST_F(InterruptTest, SignalNames) {
  EXPECT_EQ(SignalName(SIGINT), "SIGINT");
  EXPECT_EQ(SignalName(SIGTERM), "SIGTERM");
  EXPECT_EQ(SignalName(SIGUSR1), "signal " + std::to_string(SIGUSR1));
}

TEST_F(InterruptTest, ProgressSummarySaysInterrupted) {
  std::FILE* out = std::tmpfile();
  ASSERT_NE(out, nullptr);
  {
    Progress progress("bundling", 10, true, out);
    progress.Advance(3);
    SetInterruptSignalForTesting(SIGINT);
  }
  std::rewind(out);
  char buffer[256] = {};
  const size_t n = std::fread(buffer, 1, sizeof(buffer) - 1, out);
  std::fclose(out);
  const std::string line(buffer, n);
  EXPECT_NE(line.find("bundling: 3/10"), std::string::npos) << line;
  EXPECT_NE(line.find("; interrupted by SIGINT"), std::string::npos) << line;
}

}  // namespace
}  // namespace bundle
