// clshade — area light, the device side: its record (kernels/lights/area.h) and its cost.
#include <cmath>

#include "host/gpu/lights.h"
#include "loaders/lights/light.h"

namespace clshade {

static_assert(sizeof(ClsAreaLight) == 16 * (3 + CLS_AREA_MAX_VERTICES),
              "ClsAreaLight layout changed");
static_assert(alignof(ClsAreaLight) == 16, "light records must be float4-aligned");
static_assert(AreaLight::kMaxVertices == CLS_AREA_MAX_VERTICES, "one vertex limit");

void AreaLight::pack(PackedLights& out) const {
    ClsAreaLight r{};
    const int n = static_cast<int>(vertices.size());
    // "sampled"'s grid side (docs/area_lights.md): a rectangle's k × k cells, k = round(√samples);
    // a polygon's n − 2 fan triangles of k² sub-triangles each, k = round(√(samples / (n − 2))).
    const double per = rectangle ? samples : double(samples) / (n - 2);
    const int k = std::max(1, static_cast<int>(std::lround(std::sqrt(per))));
    // "exact" exists only in validate's exact scene, which the kernels do not shade: as "ltc".
    const float m = method == "sampled" ? float(CLS_AREA_SAMPLED) : float(CLS_AREA_LTC);
    r.header = f4(float(n), two_sided ? 1.0f : 0.0f, m, float(k));
    r.radiance = f4(radiance.x, radiance.y, radiance.z, rectangle ? 1.0f : 0.0f);
    const double offset = glm::dot(glm::dvec3(normal), glm::dvec3(vertices[0]));
    r.normal = f4(normal.x, normal.y, normal.z, float(offset));
    for (int i = 0; i < n; ++i) r.vertex[i] = f4(vertices[i].x, vertices[i].y, vertices[i].z, 0);
    out.area.push_back(r);
}

// Counted by hand from area_terms (kernels/lights/area.h), per lane (add/mul/compare 1, FMA 2;
// division and rsqrt 4; docs/performance.md): the side test 8; per vertex the frame 15 and M⁻¹
// 4; per clipped edge (clip 20, edge term 40) once for diffuse and, with "ltc", once for the
// LTC; the closing horizon edges; "sampled": per point 40.
double AreaLight::kernel_flops() const {
    const double n = static_cast<double>(vertices.size());
    const double edges = 60.0 * (n + 1);
    if (method == "sampled") {
        const double per = rectangle ? samples : double(samples) / (n - 2);
        const double k = std::max(1.0, std::round(std::sqrt(per)));
        const double points = rectangle ? k * k : (n - 2) * k * k;
        return 8 + 15 * n + edges + 40 * points;
    }
    return 8 + 19 * n + 2 * edges;
}

}  // namespace clshade
