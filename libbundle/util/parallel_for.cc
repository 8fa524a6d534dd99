#include "libbundle/util/parallel_for.h"

#include <omp.h>

#include <thread>

#include "libbundle/util/validation.h"

namespace bundle {

int DefaultNumThreads() { return omp_get_max_threads(); }

int ResolveNumThreads(int num_threads) {
  return num_threads > 0 ? num_threads : DefaultNumThreads();
}

namespace {

int HardwareThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? static_cast<int>(n) : 1;
}

}  // namespace

int MaxNumThreads() { return 4 * HardwareThreads(); }

bool ValidateNumThreads(const std::string& name, int num_threads,
                        std::string* error) {
  if (num_threads >= 0 && num_threads <= MaxNumThreads()) return true;
  return ValidationError(
      error, name, num_threads,
      "must be 0 (all) or 1.." + std::to_string(MaxNumThreads()) + " (4x the " +
          std::to_string(HardwareThreads()) + " hardware threads)");
}

void ParallelFor(int64_t begin, int64_t end, int num_threads,
                 const std::function<void(int64_t)>& fn) {
  if (end <= begin) return;
  const int threads = ResolveNumThreads(num_threads);
  if (threads == 1 || end - begin == 1) {
    for (int64_t i = begin; i < end; ++i) fn(i);
    return;
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int64_t i = begin; i < end; ++i) fn(i);
}

void ParallelForBlocks(
    int64_t begin, int64_t end, int64_t block_size, int num_threads,
    const std::function<void(int64_t, int64_t, int64_t)>& fn) {
  const int64_t block = block_size > 0 ? block_size : 1;
  const int64_t num_blocks = NumBlocks(begin, end, block);
  ParallelFor(0, num_blocks, num_threads, [&](int64_t b) {
    const int64_t lo = begin + b * block;
    const int64_t hi = lo + block < end ? lo + block : end;
    fn(lo, hi, b);
  });
}

}  // namespace bundle
