// clshade — an Embree 3 ray caster of the SPEC §1 pixel-centre camera rays, returning the same
// VisibilityBuffer as the rasterizer. It is the rasterizer's independent cross-check in the tests
// and its peer in the benchmarks, so the BVH build and the trace are timed apart.
#pragma once

#include <embree3/rtcore.h>

#include "host/raster/raster.h"
#include "loaders/camera.h"

namespace clshade {

class EmbreeCaster {
public:
    // Builds the BVH over all of `scene`'s triangles (Embree's own threads); throws
    // std::runtime_error when Embree reports an error.
    explicit EmbreeCaster(const Scene& scene);
    ~EmbreeCaster();
    EmbreeCaster(const EmbreeCaster&) = delete;
    EmbreeCaster& operator=(const EmbreeCaster&) = delete;

    // Traces the ray of every pixel centre of `frame` (tnear 0, no culling: two-sided) as
    // coherent 16-ray packets over 4x4 pixel blocks, spread over `threads` std::threads
    // (0 = all hardware threads). prim is the nearest hit's triangle index, or kMiss.
    VisibilityBuffer trace(const CameraFrame& frame, int threads = 0) const;

    double build_ms() const { return build_ms_; }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    double build_ms_ = 0.0;
};

}  // namespace clshade
