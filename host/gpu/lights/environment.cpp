// clshade — environment light, the device side: no record of its own. "exact" turns every texel
// of non-zero radiance into one directional record (vL = ω, E = scale·L·Δω), SPEC §3.3 term by
// term; "median-cut" packs the K lights that loading computed (loaders/lights/median_cut.h).
#include "loaders/environment.h"
#include "common/math.h"
#include "host/gpu/lights.h"
#include "loaders/lights/light.h"
#include "loaders/lights/median_cut.h"

namespace clshade {

namespace {
ClsDirectionalLight directional(const glm::dvec3& to_light, const glm::dvec3& E) {
    return directional_light(to_light.x, to_light.y, to_light.z, float(E.x), float(E.y),
                             float(E.z));
}
}  // namespace

void EnvironmentLight::pack(PackedLights& out) const {
    if (!map || scale == 0.0f) return;
    if (method == "median-cut") {
        if (median_cut)
            for (const MedianCutLight& l : *median_cut)
                out.directional.push_back(directional(l.direction, l.E));
        return;
    }
    const double rotation = glm::radians(static_cast<double>(rotation_deg));
    // A texel of zero radiance adds exactly 0: skipped.
    for (int j = 0; j < map->height; ++j) {
        const double dw = scale * environment_texel_solid_angle(j, map->width, map->height);
        for (int i = 0; i < map->width; ++i) {
            const float* L = map->texel(i, j);
            if (L[0] == 0.0f && L[1] == 0.0f && L[2] == 0.0f) continue;
            out.directional.push_back(
                directional(environment_texel_direction(i, j, map->width, map->height, rotation),
                            glm::dvec3(L[0], L[1], L[2]) * dw));
        }
    }
}

double EnvironmentLight::kernel_flops() const { return 0; }  // per texel: a directional record

}  // namespace clshade
