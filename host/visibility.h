// clshade — the visibility buffer: which triangle covers each pixel centre, 4 bytes a pixel.
// Everything else (P, N, V, material) is reconstructed from it and the scene's buffers by the
// kernels (kernels/resolve.cl) and, independently, by the reference.
#pragma once

#include <cstdint>
#include <vector>

#include "loaders/scene.h"

namespace clshade {

struct VisibilityBuffer {
    static constexpr std::uint32_t kMiss = 0xFFFFFFFFu;
    int width = 0, height = 0;
    std::vector<std::uint32_t> prim;  // row-major, (0,0) top-left; index into Scene::triangles

    std::uint32_t at(int x, int y) const { return prim[static_cast<size_t>(y) * width + x]; }
};

struct RasterOptions {
    int threads = 0;  // 0 = all hardware threads
};

// Software rasterizer (host/raster.cpp): perspective-correct, depth-tested, near-plane clipped,
// watertight (top-left fill rule on fixed-point edge functions), multi-threaded over tiles.
// Samples exactly the pixel centres (x+0.5, y+0.5) of the SPEC §1 camera.
VisibilityBuffer rasterize(const Scene& scene, const RasterOptions& options = {});

}  // namespace clshade
