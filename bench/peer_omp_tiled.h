// clshade-bench — the many-light peer (issue 11): tiled deferred shading as the ISPC examples'
// deferred renderer does it (Intel's ispc/examples/deferred: screen tiles of 16 × 16 pixels, each
// tile's min/max view depth from its G-buffer, every light's bounding sphere tested against the
// tile's frustum, then the tile's pixels shaded over its list), written in C++ with OpenMP:
// `parallel for` over tiles, and each tile shaded by peer_omp's SIMD loops (bench/peer_omp.h) over
// the tile's lights, FTZ/DAZ set in every thread. Lights are first binned to tile rows by their
// sphere's screen rectangle, so a tile tests only the lights whose rectangle covers it (what a
// good engineer adds for 100,000 lights; ISPC's example tests every light against every tile).
#pragma once

#include <cstddef>
#include <vector>

#include "bench/peer_omp.h"

namespace clshade::bench {

struct PeerCamera {
    float eye[3], forward[3], right[3], up[3];  // unit basis
    float tan_half_x, tan_half_y;
    int width, height;
};

// A light's reach for the peer: centre and radius (radius < 0: everywhere).
struct PeerSphere {
    float x, y, z, r;
};

struct PeerTiledStats {
    double cull_ms = 0, shade_ms = 0;
    double light_visits = 0;  // Σ over covered pixels of their tile's list length
};

// Shades the covered pixels of a width × height frame. `gbuf` holds the kernels' planes
// (kernels/clshade_types.h) for every pixel, stride width·height; `covered` is 1 where a
// triangle covers the pixel. Point and spot lights come with one sphere each (in `lights`'
// order); directional lights are visited by every tile. `out`: 3 planes of width·height.
void peer_omp_tiled_shade(const float* gbuf, const unsigned char* covered, const PeerCamera& cam,
                          const PeerLights& lights, const std::vector<PeerSphere>& point_spheres,
                          const std::vector<PeerSphere>& spot_spheres, float* out,
                          PeerTiledStats* stats = nullptr, int threads = 0);

}  // namespace clshade::bench
