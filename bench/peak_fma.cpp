// clshade-bench — the machine's FMA peak, measured in the same run ("peak/fma", items = flops):
// every core runs independent chains of 16-lane fused multiply-adds that never leave registers.
// Compiled with -O3 -march=native (bench/CMakeLists.txt).
#include <immintrin.h>
#include <omp.h>
#include <cstring>

#include "bench/bench_common.h"

namespace clshade::bench {
namespace {

constexpr int kChains = 16;        // independent accumulators: enough to hide FMA latency
constexpr long kSteps = 1L << 21;  // FMAs per chain per call

float fma_loop(float seed) {
#if defined(__AVX512F__)
    using V = __m512;
    constexpr int lanes = 16;
#define CLS_FMA(a, b, c) _mm512_fmadd_ps(a, b, c)
#define CLS_SET1(x) _mm512_set1_ps(x)
#else
    using V = __m256;
    constexpr int lanes = 8;
#define CLS_FMA(a, b, c) _mm256_fmadd_ps(a, b, c)
#define CLS_SET1(x) _mm256_set1_ps(x)
#endif
    (void)lanes;
    V acc[kChains];
    for (int i = 0; i < kChains; ++i) acc[i] = CLS_SET1(seed + i);
    const V a = CLS_SET1(0.999999f), b = CLS_SET1(1e-7f);
    for (long s = 0; s < kSteps; ++s)
        for (int i = 0; i < kChains; ++i) acc[i] = CLS_FMA(acc[i], a, b);
    float sum = 0;
    for (int i = 0; i < kChains; ++i) {
        alignas(64) float lane[sizeof(V) / sizeof(float)];
        std::memcpy(lane, &acc[i], sizeof lane);
        for (float x : lane) sum += x;
    }
    return sum;
}

int lanes() {
#if defined(__AVX512F__)
    return 16;
#else
    return 8;
#endif
}

const bool registered = [] {
    register_checked("peak", "fma", [] {
        auto impl = std::make_shared<CheckedImpl>();
        const int threads = omp_get_num_procs();
        impl->run = [threads] {
            float total = 0;
#pragma omp parallel for num_threads(threads) reduction(+ : total)
            for (int t = 0; t < threads; ++t) total += fma_loop(float(t));
            benchmark::DoNotOptimize(total);
        };
        impl->items = 2.0 * kChains * kSteps * lanes() * threads;  // flops: an FMA is 2
        impl->counters = {{"threads", double(threads)}, {"lanes", double(lanes())}};
        return impl;
    });
    return true;
}();

}  // namespace
}  // namespace clshade::bench
