// clshade — point light, the device side: its record (kernels/lights/point.h) and its cost.
#include "host/gpu/lights.h"
#include "loaders/lights/light.h"

namespace clshade {

static_assert(sizeof(ClsPointLight) == 32, "ClsPointLight layout changed");
static_assert(alignof(ClsPointLight) == 16, "light records must be float4-aligned");

void PointLight::pack(PackedLights& out) const {
    const float inv_range = range > 0 ? 1.0f / range : 0.0f;
    out.point.push_back({f4(position.x, position.y, position.z, inv_range),
                         f4(intensity.x, intensity.y, intensity.z, 0)});
}

// Counted by hand from toward_position (kernels/lights/incident.h), per lane: see
// docs/performance.md for the rules (add/mul/min/max/compare 1, FMA 2).
double PointLight::kernel_flops() const { return 19 + (range > 0 ? 8 : 0); }

}  // namespace clshade
