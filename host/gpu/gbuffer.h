// clshade — the G-buffer, as the host reads it back: CLS_PLANE_COUNT planes of `stride` floats,
// plane p of point i at data[p·stride + i] (kernels/clshade_types.h declares the planes). Host,
// tests and bench read it through this view, by plane name, never by a written-out index.
#pragma once

#include <cstddef>

#include <glm/glm.hpp>

#include "host/gpu/gpu_types.h"

namespace clshade {

struct GBufferView {
    const float* data = nullptr;
    size_t stride = 0;

    float at(int plane, size_t i) const { return data[static_cast<size_t>(plane) * stride + i]; }
    // Planes first, first + 1, first + 2 (CLS_PLANE_PX, CLS_PLANE_NX, CLS_PLANE_KDR, ...).
    glm::vec3 vec3(int first, size_t i) const {
        return {at(first, i), at(first + 1, i), at(first + 2, i)};
    }
    const float* plane(int p) const { return data + static_cast<size_t>(p) * stride; }
};

// The same, writable (tests and benchmarks that build G-buffers by hand).
struct GBufferWriter {
    float* data = nullptr;
    size_t stride = 0;

    float& at(int plane, size_t i) const { return data[static_cast<size_t>(plane) * stride + i]; }
    void set3(int first, size_t i, const glm::vec3& v) const {
        for (int c = 0; c < 3; ++c) at(first + c, i) = v[c];
    }
};

// The planes the AOVs come from, contiguous from plane 0: one read-back covers them.
constexpr int kAovPlaneCount = CLS_PLANE_AOV_COUNT;
static_assert(CLS_PLANE_PX == 0 && CLS_PLANE_NS < kAovPlaneCount &&
                  CLS_PLANE_KSB < kAovPlaneCount && CLS_PLANE_KAB < kAovPlaneCount &&
                  CLS_PLANE_V + 1 == kAovPlaneCount,
              "the AOV planes must be the first ones");

}  // namespace clshade
