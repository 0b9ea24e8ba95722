// clshade — per-fragment coverage tests of the rasterizer: MTL alpha cut-outs (map_d, SPEC §3.6).
//
// The rasterizer asks a CoverageTest, for the triangles it marks as tested, whether a fragment
// that wins the depth test is kept; a dropped fragment leaves what lies behind it. Any pass that
// rasterizes the scene — the camera's visibility buffer, a depth-only shadow-map view, pinhole or
// orthographic — gets the same holes by passing an AlphaCutout built for its own frame
// (RasterOptions::coverage; rasterize() and the depth passes build one for their frame when the
// scene has a map_d and none is given).
#pragma once

#include <cstdint>
#include <vector>

#include "loaders/camera.h"
#include "loaders/scene.h"

namespace clshade {

class CoverageTest {
public:
    virtual ~CoverageTest() = default;
    // Whether triangle `prim` needs asking at all (false: every fragment of it is kept).
    bool tested(std::uint32_t prim) const { return prim < tested_.size() && tested_[prim] != 0; }
    // Whether the fragment of `prim` at pixel (x, y) (its centre (x + 0.5, y + 0.5)) is kept.
    virtual bool keeps(std::uint32_t prim, int x, int y) const = 0;
    bool any() const { return any_; }

protected:
    std::vector<std::uint8_t> tested_;
    bool any_ = false;
};

// SPEC §3.6 map_d: a fragment is kept where d × alpha ≥ 0.5, alpha the map filtered as the scene's
// colour maps are (texture_filter; docs/textures.md) over the fragment's exact footprint in
// `frame`. Triangles without `vt` or whose material has no map_d are not tested.
class AlphaCutout : public CoverageTest {
public:
    AlphaCutout(const Scene& scene, const CameraFrame& frame);
    // The same for an orthographic frame (a directional or median-cut light's shadow map): rays
    // parallel to frame.forward, pixel position (px, py) on the ray from frame.eye +
    // ((px − W/2)/ortho_scale)·right + ((H/2 − py)/ortho_scale)·up (ortho_scale > 0 pixels a unit).
    AlphaCutout(const Scene& scene, const CameraFrame& frame, double ortho_scale);
    bool keeps(std::uint32_t prim, int x, int y) const override;

private:
    const Scene& scene_;
    CameraFrame frame_;
    double ortho_scale_ = 0.0;  // 0: the pinhole frame
};

}  // namespace clshade
