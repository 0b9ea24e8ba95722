// clshade — spot light, the reference's own (SPEC §3.2), double precision.
#include <cmath>

#include "common/math.h"
#include "reference/model.h"

namespace clshade {

namespace {

// Spot falloff (pbrt-v3 SpotLight::Falloff, as SPEC §3.2 restates it): 0 if cosθ < cosT, 1 if
// cosθ >= cosF, else δ⁴ with δ = (cosθ − cosT)/(cosF − cosT).
double spot_falloff(double cos_theta, double total_width_deg, double falloff_start_deg) {
    const double cosT = std::cos(radians(total_width_deg));
    const double cosF = std::cos(radians(falloff_start_deg));
    if (cos_theta < cosT) return 0.0;
    if (cos_theta >= cosF) return 1.0;  // also covers cosF == cosT (no division by zero)
    const double delta = (cos_theta - cosT) / (cosF - cosT);
    return (delta * delta) * (delta * delta);
}

}  // namespace

// As a point light, times falloff(cosθ) with cosθ = (−vL)·normalize(D). A zero direction
// contributes nothing (the loader rejects it; this keeps the reference NaN-free).
glm::dvec3 SpotLight::reference_contribution(const reference::SurfacePoint& s,
                                             const reference::Shading& sh) const {
    using namespace reference;
    const glm::dvec3 to_light = d3(position) - s.P;
    const double d = glm::length(to_light);
    const double d_len = glm::length(d3(direction));
    if (!(d > 0.0) || !(d_len > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = to_light / d;
    const double cos_theta = glm::dot(-vL, d3(direction) / d_len);
    const double falloff = spot_falloff(cos_theta, total_width_deg, falloff_start_deg);
    const glm::dvec3 E = d3(intensity) / (d * d) * range_window(d, range) * falloff;
    return shadowed_contribution(s, sh, shadow.enabled, 0, vL, E, d);
}

}  // namespace clshade
