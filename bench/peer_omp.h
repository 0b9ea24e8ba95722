// clshade-bench — the peer: the same shading (SPEC §3.2, Blinn-Phong or Phong, point, spot and
// directional lights with the range window) as a C++ programmer would write it without OpenCL:
// structure of arrays, OpenMP `parallel for` over blocks of pixels, `omp simd` over the pixels of
// a block, the library's expf/logf for x^Ns (vectorised by glibc's libmvec under -ffast-math).
// bench/peer_omp.cpp is compiled with -O3 -march=native -ffast-math (bench/CMakeLists.txt).
#pragma once

#include <cstddef>
#include <vector>

namespace clshade::bench {

// Lights as flat arrays, one per field (what the peer's inner loops read as uniforms).
struct PeerLights {
    // point: position, 1/range (0 = no window), intensity
    std::vector<float> px, py, pz, p_inv_range, pr, pg, pb;
    // spot: as point, plus unit direction D, cos(total width), 1/(cosF − cosT)
    std::vector<float> sx, sy, sz, s_inv_range, sr, sg, sb, sdx, sdy, sdz, s_cos_total, s_inv_band;
    // directional: unit direction toward the light, radiance
    std::vector<float> dx, dy, dz, dr, dg, db;
    bool phong = false;
};

// Shades points [0, count) of a G-buffer in the kernels' plane layout (plane p of point i at
// gbuf[p * stride + i], kernels/clshade_types.h) into 3 planes of `stride` floats (R, G, B).
// `threads` 0 = all cores. poly_pow: x^Ns from short log2/exp2 polynomials (the kernel's idea,
// peer_omp_fastpow) instead of the library's expf/logf (peer_omp).
void peer_omp_shade(const float* gbuf, size_t stride, size_t count, const PeerLights& lights,
                    float* out, int threads = 0, bool poly_pow = false);

}  // namespace clshade::bench
