// clshade-bench — the peer: the same shading (SPEC §3.2, Blinn-Phong or Phong, point, spot and
// directional lights with the range window) as a C++ programmer would write it without OpenCL:
// structure of arrays, OpenMP `parallel for` over blocks of pixels, `omp simd` over the pixels of
// a block, the library's expf/logf for x^Ns (vectorised by glibc's libmvec under -ffast-math).
// bench/peer_omp.cpp is compiled with -O3 -march=native -ffast-math (bench/CMakeLists.txt).
#pragma once

#include <cstddef>
#include <cstdint>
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

// The frame peer (frame/<example>/peer_omp): what `clshade render` does after rasterizing — resolve
// (SPEC §3.1) and shade every covered pixel of a visibility buffer — as an OpenMP C++ renderer
// would: threads over chunks of kBlock consecutive pixels, each chunk's covered pixels resolved
// (Möller–Trumbore in double, the kernel's fallback for grazing rays) into a structure-of-arrays
// block that stays in L1, shaded there by the same loops as peer_omp_shade, written to the image.
// It has no double-precision sign pass near terminators (the kernel's extra cost; bench check:
// bench/frame_bench.cpp).
struct PeerFrameScene {
    int width = 0, height = 0;
    double eye[3], forward[3], right[3], up[3], tan_half_x = 0, tan_half_y = 0;
    std::vector<double> positions, normals;  // xyz per vertex / normal (world)
    std::vector<std::uint32_t> tris;         // 7 a triangle: v0 v1 v2 n0 n1 n2 material
    // per material: Kd, Ks as used (0 for illum 1), Ka∘Ia + Ke, Ns, unlit (illum 0)
    std::vector<float> kd, ks, base, ns, unlit;  // 3 floats a material for the colours
    float background[3] = {0, 0, 0};
    PeerLights lights;
};

// rgb: width × height × 3 floats, row-major RGB; misses take the background.
void peer_omp_frame(const PeerFrameScene& scene, const std::uint32_t* prim, float* rgb,
                    int threads = 0, bool poly_pow = true);

}  // namespace clshade::bench
