// The kernel of brute-force descriptor matching: every dot product between
// the rows of two float descriptor matrices.
#ifndef LIBBUNDLE_FEATURES_INTERNAL_DESCRIPTOR_DOTS_H_
#define LIBBUNDLE_FEATURES_INTERNAL_DESCRIPTOR_DOTS_H_

namespace bundle {
namespace internal {

// out[q * num_data + d] = data row d . query row q (rows of `dim` floats,
// contiguous). On x86-64 CPUs with AVX2 and FMA, and dim a multiple of 8, a
// register-blocked AVX2 kernel; otherwise Eigen's matrix product (compiled
// for the baseline ISA). The two sum in different orders, so on general
// floats they agree to rounding; on SIFT's integer-valued descriptors
// (OpenCV stores saturate_cast<uchar> values, so every partial sum of a
// 128-D product is an integer below 128 * 255^2 < 2^24) both are exact and
// bit-identical.
void DescriptorDots(const float* data, int num_data, const float* queries,
                    int num_queries, int dim, float* out);

// Whether DescriptorDots takes the AVX2 kernel for this `dim` on this CPU.
bool DescriptorDotsUseAvx2(int dim);

// The portable path alone (tests compare the two).
void DescriptorDotsPortable(const float* data, int num_data,
                            const float* queries, int num_queries, int dim,
                            float* out);

}  // namespace internal
}  // namespace bundle

#endif  // LIBBUNDLE_FEATURES_INTERNAL_DESCRIPTOR_DOTS_H_
