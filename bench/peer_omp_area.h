// clshade-bench — the area-light peer (area/<n>/peer_omp): SPEC §3.4's "ltc" method as a C++
// programmer would write it without OpenCL, for the same table (kernels/ltc_table.h, as data):
// structure of arrays over blocks of pixels, OpenMP threads over the blocks, `omp simd` over the
// pixels of a block, one loop per light with its vertex count a template argument (the clip and
// the edge sums fully unrolled), FTZ/DAZ set in every thread. Per pixel, once: the LTC frame and
// the bilinear table entry; per pixel and light: Lambert's clipped edge sum (diffuse, exact) and
// the transformed polygon's clamped-cosine and solid-angle sums (specular). bench/peer_omp_area.cpp
// is compiled with -O3 -march=native -ffast-math (bench/CMakeLists.txt).
#pragma once

#include <cstddef>
#include <vector>

namespace clshade::bench {

// One area light as the peer reads it (from the host's packing, ClsAreaLight).
struct PeerAreaLight {
    int n = 0;  // vertices, 3…16
    bool two_sided = false;
    float nx = 0, ny = 0, nz = 0, offset = 0;  // unit normal of the emitting side, n · vertex 0
    float r = 0, g = 0, b = 0;                 // L_e
    float vx[16] = {}, vy[16] = {}, vz[16] = {};
};

// Shades points [0, count) of a G-buffer in the kernels' plane layout (plane p of point i at
// gbuf[p * stride + i]) under `lights` (all "ltc") into 3 planes of `stride` floats (R, G, B).
// `table`: cls_ltc_blinn_phong or cls_ltc_phong. `threads` 0 = all cores. poly_atan: atan2 from a
// short polynomial of the peer's own instead of the library's atan2f (glibc's libmvec clone).
void peer_omp_area_shade(const float* gbuf, size_t stride, size_t count,
                         const std::vector<PeerAreaLight>& lights, const float* table, float* out,
                         int threads = 0, bool poly_atan = false);

}  // namespace clshade::bench
