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

}  // namespace clshade
