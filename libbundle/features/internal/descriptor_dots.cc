#include "libbundle/features/internal/descriptor_dots.h"

#include <Eigen/Core>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define BUNDLE_HAVE_AVX2_KERNEL 1
#endif

namespace bundle {
namespace internal {
namespace {

#ifdef BUNDLE_HAVE_AVX2_KERNEL
// Lane i of the result: the sum of the eight lanes of v[i].
__attribute__((target("avx2,fma"))) inline __m256 HorizontalSums(
    const __m256 v[8]) {
  const __m256 s01 = _mm256_hadd_ps(v[0], v[1]);
  const __m256 s23 = _mm256_hadd_ps(v[2], v[3]);
  const __m256 s45 = _mm256_hadd_ps(v[4], v[5]);
  const __m256 s67 = _mm256_hadd_ps(v[6], v[7]);
  // Per 128-bit half: partial sums of v0..v3 and of v4..v7.
  const __m256 s0123 = _mm256_hadd_ps(s01, s23);
  const __m256 s4567 = _mm256_hadd_ps(s45, s67);
  const __m256 low = _mm256_permute2f128_ps(s0123, s4567, 0x20);
  const __m256 high = _mm256_permute2f128_ps(s0123, s4567, 0x31);
  return _mm256_add_ps(low, high);
}

// Four data rows against two queries: eight accumulators, six loads per
// eight fused multiply-adds.
__attribute__((target("avx2,fma"))) void Dots4x2(const float* data, int dim,
                                                 const float* q0,
                                                 const float* q1, float* out0,
                                                 float* out1) {
  __m256 acc[8];
  for (__m256& a : acc) a = _mm256_setzero_ps();
  for (int k = 0; k < dim; k += 8) {
    const __m256 a = _mm256_loadu_ps(q0 + k);
    const __m256 b = _mm256_loadu_ps(q1 + k);
    for (int r = 0; r < 4; ++r) {
      const __m256 d = _mm256_loadu_ps(data + r * dim + k);
      acc[r] = _mm256_fmadd_ps(d, a, acc[r]);
      acc[4 + r] = _mm256_fmadd_ps(d, b, acc[4 + r]);
    }
  }
  const __m256 sums = HorizontalSums(acc);
  _mm_storeu_ps(out0, _mm256_castps256_ps128(sums));
  _mm_storeu_ps(out1, _mm256_extractf128_ps(sums, 1));
}

__attribute__((target("avx2,fma"))) float Dot(const float* a, const float* b,
                                              int dim) {
  __m256 acc = _mm256_setzero_ps();
  for (int k = 0; k < dim; k += 8) {
    acc = _mm256_fmadd_ps(_mm256_loadu_ps(a + k), _mm256_loadu_ps(b + k), acc);
  }
  __m256 v[8] = {acc, acc, acc, acc, acc, acc, acc, acc};
  return _mm256_cvtss_f32(HorizontalSums(v));
}

__attribute__((target("avx2,fma"))) void DescriptorDotsAvx2(
    const float* data, int num_data, const float* queries, int num_queries,
    int dim, float* out) {
  const int data_blocked = num_data - num_data % 4;
  int q = 0;
  for (; q + 1 < num_queries; q += 2) {
    const float* q0 = queries + static_cast<size_t>(q) * dim;
    const float* q1 = q0 + dim;
    float* out0 = out + static_cast<size_t>(q) * num_data;
    float* out1 = out0 + num_data;
    for (int d = 0; d < data_blocked; d += 4) {
      Dots4x2(data + static_cast<size_t>(d) * dim, dim, q0, q1, out0 + d,
              out1 + d);
    }
    for (int d = data_blocked; d < num_data; ++d) {
      out0[d] = Dot(data + static_cast<size_t>(d) * dim, q0, dim);
      out1[d] = Dot(data + static_cast<size_t>(d) * dim, q1, dim);
    }
  }
  if (q < num_queries) {
    const float* q0 = queries + static_cast<size_t>(q) * dim;
    float* out0 = out + static_cast<size_t>(q) * num_data;
    for (int d = 0; d < num_data; ++d) {
      out0[d] = Dot(data + static_cast<size_t>(d) * dim, q0, dim);
    }
  }
}
#endif  // BUNDLE_HAVE_AVX2_KERNEL

}  // namespace

void DescriptorDotsPortable(const float* data, int num_data,
                            const float* queries, int num_queries, int dim,
                            float* out) {
  using RowMatrix =
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMatrix> data_map(data, num_data, dim);
  const Eigen::Map<const RowMatrix> query_map(queries, num_queries, dim);
  Eigen::Map<Eigen::MatrixXf> out_map(out, num_data, num_queries);
  out_map.noalias() = data_map * query_map.transpose();
}

bool DescriptorDotsUseAvx2(int dim) {
#ifdef BUNDLE_HAVE_AVX2_KERNEL
  return dim > 0 && dim % 8 == 0 && __builtin_cpu_supports("avx2") &&
         __builtin_cpu_supports("fma");
#else
  (void)dim;
  return false;
#endif
}

void DescriptorDots(const float* data, int num_data, const float* queries,
                    int num_queries, int dim, float* out) {
#ifdef BUNDLE_HAVE_AVX2_KERNEL
  if (DescriptorDotsUseAvx2(dim)) {
    DescriptorDotsAvx2(data, num_data, queries, num_queries, dim, out);
    return;
  }
#endif
  DescriptorDotsPortable(data, num_data, queries, num_queries, dim, out);
}

}  // namespace internal
}  // namespace bundle
