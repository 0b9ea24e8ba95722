// clshade — point light, the reference's own (SPEC §3.2), double precision.
#include <cmath>

#include "reference/model.h"

namespace clshade {

// d = ‖P_L − P‖, vL = (P_L − P)/d, E = I/d² (times the range window). A light exactly at P
// (d = 0) contributes nothing: vL is undefined there.
glm::dvec3 PointLight::reference_contribution(const reference::SurfacePoint& s,
                                              const reference::Shading& sh) const {
    using namespace reference;
    const glm::dvec3 to_light = d3(position) - s.P;
    const double d = glm::length(to_light);
    if (!(d > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = to_light / d;
    const glm::dvec3 E = d3(intensity) / (d * d) * range_window(d, range);
    return shadowed_contribution(s, sh, shadow.enabled, 0, vL, E, d);
}

}  // namespace clshade
