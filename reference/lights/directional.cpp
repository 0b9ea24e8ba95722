// clshade — directional light, the reference's own (SPEC §3.2), double precision.
#include <limits>

#include "reference/model.h"

namespace clshade {

// vL = −normalize(direction), E = radiance. A zero direction contributes nothing.
glm::dvec3 DirectionalLight::reference_contribution(const reference::SurfacePoint& s,
                                                    const reference::Shading& sh) const {
    using namespace reference;
    const double d_len = glm::length(d3(direction));
    if (!(d_len > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = -d3(direction) / d_len;
    return shadowed_contribution(s, sh, shadow.enabled, 0, vL, d3(radiance),
                                 std::numeric_limits<double>::infinity());
}

}  // namespace clshade
