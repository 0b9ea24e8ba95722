// clshade — directional light, the device side: its record (kernels/lights/directional.h).
#include "host/gpu/lights.h"
#include "loaders/lights/light.h"

namespace clshade {

static_assert(sizeof(ClsDirectionalLight) == 48, "ClsDirectionalLight layout changed");
static_assert(alignof(ClsDirectionalLight) == 16, "light records must be float4-aligned");

void DirectionalLight::pack(PackedLights& out) const {
    // vL in double: the kernel's sign test uses the residual (to_light_lo).
    const glm::dvec3 to_light = -glm::normalize(glm::dvec3(direction));
    out.directional.push_back(
        directional_light(to_light.x, to_light.y, to_light.z, radiance.x, radiance.y, radiance.z));
}

double DirectionalLight::kernel_flops() const { return 0; }  // vL and E are the record

}  // namespace clshade
