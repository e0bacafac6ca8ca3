// The reconstruction kernels (scalar tail, 8 lanes with its AVX2 and default
// clones, 16 lanes on AVX-512) give the same bits for every shape: the
// decoder's output may not depend on the CPU it runs on.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

// The kernels live in an anonymous namespace; this test compiles them again
// (under another name for the entry point, which the library also defines).
#define reconstruct_targets reconstruct_targets_under_test
#include "common/reconstruct.cpp"
#undef reconstruct_targets

namespace dmc {
namespace {

TEST(Reconstruct, EveryKernelGivesTheSameBits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-2.f, 2.f);
  for (uint32_t V : {1u, 7u, 8u, 15u, 16u, 17u, 40u, 1003u})
    for (uint32_t T : {1u, 2u, 3u, 5u})
      for (uint32_t N : {0u, 1u, 3u, 48u}) {
        std::vector<float> Ct(size_t(N) * V), W(size_t(3) * T * N), A(3 * T);
        for (float& x : Ct) x = d(rng);
        for (float& x : W) x = d(rng);
        for (float& x : A) x = d(rng);
        const size_t n = size_t(T) * V * 3;
        std::vector<float> ref(n), eight(n), wide(n), api(n);
        tail(0, V, T, N, Ct.data(), W.data(), A.data(), ref.data());
        kernel(V, T, N, Ct.data(), W.data(), A.data(), eight.data());
        reconstruct_targets_under_test(V, T, N, Ct.data(), W.data(), A.data(), api.data());
        EXPECT_EQ(std::memcmp(ref.data(), eight.data(), n * 4), 0) << V << " " << T << " " << N;
        EXPECT_EQ(std::memcmp(ref.data(), api.data(), n * 4), 0) << V << " " << T << " " << N;
#if defined(DMC_X86_DISPATCH)
        if (__builtin_cpu_supports("avx512f")) {
          kernel512(V, T, N, Ct.data(), W.data(), A.data(), wide.data());
          EXPECT_EQ(std::memcmp(ref.data(), wide.data(), n * 4), 0) << V << " " << T << " " << N;
        }
#endif
      }
}

}  // namespace
}  // namespace dmc
