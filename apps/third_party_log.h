// The one place third-party logging goes through. bundlekit itself reports
// through Status and its own lines; glog carries only what the libraries log
// (Ceres: e.g. "Error in evaluating the ResidualBlock ... Residuals: -inf",
// normal when a NIST start overflows during a line search) and CHECK
// failures. By default those warnings and errors are not printed but
// counted, and the count is reported once when the process ends; --verbose
// prints them as they come. FATAL messages (failed CHECKs) always print.
#ifndef APPS_THIRD_PARTY_LOG_H_
#define APPS_THIRD_PARTY_LOG_H_

#include <cstdint>

#include <CLI/CLI.hpp>

namespace bundle {

// Initialises glog (once, from main) with the capture above.
void InitThirdPartyLogging(const char* argv0);

// Adds --verbose to a command whose libraries log (Ceres).
void AddVerboseFlag(CLI::App* command);

// WARNING and ERROR messages of the libraries so far.
int64_t NumThirdPartyMessages();

// "bundlekit: N messages of the solver libraries (glog) were not shown;
// --verbose shows them" on stderr when some were hidden; nothing otherwise.
void ReportHiddenThirdPartyMessages();

}  // namespace bundle

#endif  // APPS_THIRD_PARTY_LOG_H_
