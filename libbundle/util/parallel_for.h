// The one door to parallelism (STYLE.md): OpenMP behind a small interface.
//
// Reductions are deterministic: the range is cut into blocks whose size does
// not depend on the thread count, each block is reduced serially and the block
// results are combined in block order, so 1 and N threads give the same bits.
#ifndef LIBBUNDLE_UTIL_PARALLEL_FOR_H_
#define LIBBUNDLE_UTIL_PARALLEL_FOR_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bundle {

// Threads to use when an options struct says 0 ("all"): omp_get_max_threads().
int DefaultNumThreads();
// Resolves an options value: <= 0 means DefaultNumThreads().
int ResolveNumThreads(int num_threads);

// The most threads a user may ask for (--threads, *.num_threads keys): 4x the
// hardware threads. More only oversubscribes the cores, and far more makes
// libgomp fail to create them (it aborts or crashes inside GOMP_parallel).
int MaxNumThreads();
// A thread count from the command line or a config: 0 (all) or
// 1..MaxNumThreads(). Otherwise writes "<name> = <value>; must be 0 (all) or
// 1..N (4x the K hardware threads)" to *error (when non-null) and returns
// false.
bool ValidateNumThreads(const std::string& name, int num_threads,
                        std::string* error);

// Calls fn(i) for every i in [begin, end) on up to num_threads threads
// (<= 0: all). fn must be safe to call concurrently for distinct i.
void ParallelFor(int64_t begin, int64_t end, int num_threads,
                 const std::function<void(int64_t)>& fn);

// Calls fn(block_begin, block_end, block_index) for consecutive blocks of at
// most block_size indices covering [begin, end). The partition depends only on
// (begin, end, block_size), never on num_threads.
void ParallelForBlocks(
    int64_t begin, int64_t end, int64_t block_size, int num_threads,
    const std::function<void(int64_t, int64_t, int64_t)>& fn);

// Number of blocks ParallelForBlocks makes.
inline int64_t NumBlocks(int64_t begin, int64_t end, int64_t block_size) {
  return end <= begin ? 0 : (end - begin + block_size - 1) / block_size;
}

// Deterministic reduction: partial = map(block_begin, block_end) per block,
// then result = combine(...combine(init, partial_0)..., partial_{n-1}).
template <typename T, typename MapFn, typename CombineFn>
T ParallelReduce(int64_t begin, int64_t end, int64_t block_size,
                 int num_threads, T init, const MapFn& map,
                 const CombineFn& combine) {
  std::vector<T> partials(NumBlocks(begin, end, block_size), init);
  ParallelForBlocks(begin, end, block_size, num_threads,
                    [&](int64_t b, int64_t e, int64_t block) {
                      partials[block] = map(b, e);
                    });
  T result = init;
  for (const T& partial : partials) result = combine(result, partial);
  return result;
}

}  // namespace bundle

#endif  // LIBBUNDLE_UTIL_PARALLEL_FOR_H_
