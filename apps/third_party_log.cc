#include "apps/third_party_log.h"

#include <atomic>
#include <cstdio>
#include <string>

#include <glog/logging.h>

namespace bundle {
namespace {

std::atomic<bool> g_verbose{false};
std::atomic<int64_t> g_num_messages{0};
std::atomic<int64_t> g_num_hidden{0};

// Receives every message glog lets through (WARNING and above).
class CountingSink : public google::LogSink {
 public:
  void send(google::LogSeverity severity, const char* full_filename,
            const char* base_filename, int line,
            const google::LogMessageTime& time, const char* message,
            size_t message_len) override {
    if (severity >= google::GLOG_FATAL) return;  // glog prints those itself
    ++g_num_messages;
    if (!g_verbose.load()) {
      ++g_num_hidden;
      return;
    }
    std::fprintf(stderr, "%c %s:%d] %.*s\n",
                 google::GetLogSeverityName(severity)[0], base_filename, line,
                 static_cast<int>(message_len), message);
  }
};

}  // namespace

void InitThirdPartyLogging(const char* argv0) {
  google::InitGoogleLogging(argv0);
  FLAGS_logtostderr = false;
  FLAGS_alsologtostderr = false;
  FLAGS_minloglevel = google::GLOG_WARNING;
  // Only FATAL reaches stderr directly; no log files anywhere.
  google::SetStderrLogging(google::GLOG_FATAL);
  for (google::LogSeverity s = google::GLOG_INFO; s < google::NUM_SEVERITIES;
       ++s) {
    google::SetLogDestination(s, "");
  }
  static CountingSink sink;
  google::AddLogSink(&sink);
}

void AddVerboseFlag(CLI::App* command) {
  command->add_flag_callback(
      "--verbose", [] { g_verbose = true; },
      "Show the solver libraries' own warnings (Ceres via glog); by default "
      "they are counted and only their number is reported");
}

int64_t NumThirdPartyMessages() { return g_num_messages.load(); }

void ReportHiddenThirdPartyMessages() {
  const int64_t hidden = g_num_hidden.load();
  if (hidden == 0) return;
  std::fprintf(stderr,
               "bundlekit: %lld warning(s) of the solver libraries (Ceres, "
               "glog) were not shown; --verbose shows them\n",
               static_cast<long long>(hidden));
}

}  // namespace bundle
