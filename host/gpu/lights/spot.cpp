// clshade — spot light, the device side: its record (kernels/lights/spot.h) and its cost.
#include <cmath>

#include "common/math.h"
#include "host/gpu/lights.h"
#include "loaders/lights/light.h"

namespace clshade {

static_assert(sizeof(ClsSpotLight) == 64, "ClsSpotLight layout changed");
static_assert(alignof(ClsSpotLight) == 16, "light records must be float4-aligned");

void SpotLight::pack(PackedLights& out) const {
    const float inv_range = range > 0 ? 1.0f / range : 0.0f;
    // cos of the float angle times a float π, as round 1 packed it (the images stay bit-identical).
    const double cos_total = std::cos(total_width_deg * kPiF / 180.0);
    const double cos_falloff = std::cos(falloff_start_deg * kPiF / 180.0);
    const double band = cos_falloff - cos_total;
    // falloff_start == total_width: a hard edge, δ jumps from 0 to 1.
    const float inv_band = band > 1e-12 ? static_cast<float>(1.0 / band) : 1e30f;
    const glm::vec3 d = glm::normalize(direction);
    out.spot.push_back({f4(position.x, position.y, position.z, inv_range),
                        f4(intensity.x, intensity.y, intensity.z, static_cast<float>(cos_total)),
                        f4(d.x, d.y, d.z, inv_band),
                        f4(0, 0, 0, 0)});  // shadow: set by pack_lights
}

// toward_position (19, + 8 for the range window) and the falloff (13), per lane.
double SpotLight::kernel_flops() const { return 32 + (range > 0 ? 8 : 0); }

}  // namespace clshade
