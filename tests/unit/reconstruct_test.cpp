// The reconstruction kernel (with its AVX2 and default clones) gives the
// same bits as the plain ordered sum for every shape: the decoder's output
// may not depend on the CPU it runs on.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

// The kernels live in an anonymous namespace; this test compiles them again
// (under another name for the entry point, which the library also defines).
#define reconstruct_targets reconstruct_targets_under_test
#define pack_features pack_features_under_test
#include "common/reconstruct.cpp"
#undef reconstruct_targets
#undef pack_features

namespace dmc {
namespace {

// The kernel's blocks, vector lanes and target groups must not change a
// bit: every element is the spec's ordered sum.
TEST(Reconstruct, KernelEqualsTheOrderedSum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-2.f, 2.f);
  std::uniform_int_distribution<int32_t> c(-3000, 3000);
  for (uint32_t V : {1u, 7u, 8u, 15u, 16u, 17u, 40u, 1003u})
    for (uint32_t T : {1u, 2u, 3u, 5u, 40u})
      for (uint32_t N : {0u, 1u, 3u, 48u, 200u}) {
        std::vector<int32_t> C(size_t(N) * V);
        std::vector<float> W(size_t(3) * T * N), A(3 * T), packed(packed_features_floats(V, N));
        for (int32_t& x : C) x = c(rng);
        for (float& x : W) x = d(rng);
        for (float& x : A) x = d(rng);
        const size_t n = size_t(T) * V * 3;
        std::vector<float> ref(n), api(n);
        for (uint32_t t = 0; t < T; ++t)
          for (uint32_t v = 0; v < V; ++v)
            for (uint32_t i = 0; i < 3; ++i) {
              float acc = A[3 * t + i];
              for (uint32_t j = 0; j < N; ++j) acc = acc + float(C[size_t(v) * N + j]) * W[(3 * t + i) * size_t(N) + j];
              ref[(size_t(t) * V + v) * 3 + i] = acc;
            }
        pack_features_under_test(V, N, C.data(), packed.data());
        reconstruct_targets_under_test(V, T, N, packed.data(), W.data(), A.data(), api.data());
        EXPECT_EQ(std::memcmp(ref.data(), api.data(), n * 4), 0) << V << " " << T << " " << N;
      }
}

}  // namespace
}  // namespace dmc
