// clshade — environment light, the reference's own (SPEC §3.3), double precision: its own texel
// → ω and Δω, and its own view lookup for the visible background.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "common/math.h"
#include "loaders/environment.h"
#include "loaders/lights/median_cut.h"
#include "reference/model.h"

namespace clshade {

// Environment light (SPEC §3.3): every texel (i, j) of the W × H latitude-longitude map is a
// directional light toward ω with E = scale · L_texel · Δω, where u = (i+0.5)/W, v = (j+0.5)/H,
// θ = π·v, φ = 2π·(u − 0.5) + rotation, ω = (sinθ·sinφ, cosθ, −sinθ·cosφ),
// Δω = (2π/W)·(π/H)·sinθ. A texel of zero radiance contributes exactly 0 and is skipped.
//
// "median-cut": the K directional lights that loading computed from the map
// (loaders/lights/median_cut.h) are data; each is evaluated here as SPEC §3.2's directional
// light, vL = its direction, E = its E, by this file's own code.
glm::dvec3 EnvironmentLight::reference_contribution(const reference::SurfacePoint& s,
                                                    const reference::Shading& sh) const {
    using namespace reference;
    if (!map) throw std::invalid_argument("reference: environment light without a loaded map");
    if (method == "median-cut") {
        glm::dvec3 sum(0.0);
        // Shadowed: each light k by its own map k (SPEC §3.5).
        if (median_cut)
            for (size_t k = 0; k < median_cut->size(); ++k)
                sum += shadowed_contribution(s, sh, shadow.enabled, k, (*median_cut)[k].direction,
                                             (*median_cut)[k].E,
                                             std::numeric_limits<double>::infinity());
        return sum;
    }
    const EnvironmentLight& l = *this;
    const int W = map->width, H = map->height;
    const double rotation = radians(l.rotation_deg);
    // sinφ and cosφ depend on the column only: computed once a call, not once a texel.
    std::vector<double> sin_phi(W), cos_phi(W);
    for (int i = 0; i < W; ++i) {
        const double phi = 2.0 * kPi * ((i + 0.5) / W - 0.5) + rotation;
        sin_phi[i] = std::sin(phi);
        cos_phi[i] = std::cos(phi);
    }
    glm::dvec3 sum(0.0);
    for (int j = 0; j < H; ++j) {
        const double theta = kPi * (j + 0.5) / H;
        const double sin_theta = std::sin(theta), cos_theta = std::cos(theta);
        const double d_omega = (2.0 * kPi / W) * (kPi / H) * sin_theta;
        for (int i = 0; i < W; ++i) {
            const float* L = map->texel(i, j);
            if (L[0] == 0.0f && L[1] == 0.0f && L[2] == 0.0f) continue;
            const glm::dvec3 omega(sin_theta * sin_phi[i], cos_theta, -sin_theta * cos_phi[i]);
            const glm::dvec3 E = double(l.scale) * glm::dvec3(L[0], L[1], L[2]) * d_omega;
            sum += light_contribution(s, sh, omega, E);
        }
    }
    return sum;
}

namespace reference {

// What a camera ray that hits nothing sees of a visible environment (docs/environment.md): the
// map bilinearly interpolated at the ray's direction d, times scale. Inverting SPEC §3.3's ω:
// θ = acos(d.y), φ = atan2(d.x, −d.z), u = (φ − rotation)/2π + 0.5, v = θ/π. Texel centres sit at
// u = (i+0.5)/W, v = (j+0.5)/H; columns wrap around (longitude), rows clamp at the poles.
glm::dvec3 environment_seen(const EnvironmentLight& l, const glm::dvec3& d) {
    const EnvironmentMap& map = *l.map;
    const int W = map.width, H = map.height;
    const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
    const double phi = std::atan2(d.x, -d.z);
    double u = (phi - radians(l.rotation_deg)) / (2.0 * kPi) + 0.5;
    u -= std::floor(u);
    const double v = theta / kPi;
    const double x = u * W - 0.5, y = v * H - 0.5;  // continuous texel coordinates
    const double x0 = std::floor(x), y0 = std::floor(y);
    const double fx = x - x0, fy = y - y0;
    auto col = [&](double c) {
        return static_cast<int>(((static_cast<long long>(c) % W) + W) % W);
    };
    auto row = [&](double r) { return static_cast<int>(std::clamp(r, 0.0, H - 1.0)); };
    auto at = [&](int i, int j) {
        const float* t = map.texel(i, j);
        return glm::dvec3(t[0], t[1], t[2]);
    };
    const int i0 = col(x0), i1 = col(x0 + 1), j0 = row(y0), j1 = row(y0 + 1);
    const glm::dvec3 top = (1 - fx) * at(i0, j0) + fx * at(i1, j0);
    const glm::dvec3 bottom = (1 - fx) * at(i0, j1) + fx * at(i1, j1);
    return double(l.scale) * ((1 - fy) * top + fy * bottom);
}

}  // namespace reference

}  // namespace clshade
