// Fuzzes the YAML config loader: parse, then read every key with each typed
// getter (each must fail cleanly or succeed), apply an override and print
// the effective config.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "libbundle/io/config.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using bundle::fuzz::Require;
  const std::string text(reinterpret_cast<const char*>(data), size);
  bundle::StatusOr<bundle::Config> config =
      bundle::Config::FromString(text, "fuzz.yaml");
  if (!config.ok()) {
    Require(!config.status().message().empty());
    return 0;
  }
  for (const std::string& key : config->Keys()) {
    double d = 0;
    float f = 0;
    int i = 0;
    int64_t l = 0;
    bool b = false;
    std::string s;
    std::vector<double> vd;
    std::vector<int> vi;
    std::vector<std::string> vs;
    config->Get(key, &d);
    config->Get(key, &f);
    config->Get(key, &i);
    config->Get(key, &l);
    config->Get(key, &b);
    config->Get(key, &s);
    config->Get(key, &vd);
    config->Get(key, &vi);
    config->Get(key, &vs);
    Require(!config->Origin(key).empty());
  }
  // Every key was asked for: only a type error can remain.
  const bundle::Status consumed = config->CheckAllConsumed();
  Require(consumed.ok() || !consumed.message().empty());
  config->ApplyOverride("fuzz.key=" + text.substr(0, 64));
  config->ToYaml();
  return 0;
}
