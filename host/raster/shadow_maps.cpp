#include "host/raster/shadow_maps.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/timer.h"
#include "loaders/camera.h"
#include "loaders/lights/median_cut.h"

namespace clshade {

namespace {

// A spot map's half-angle: the cone plus one degree, so that the filter's taps at the rim stay
// inside the map.
constexpr double kSpotMarginDeg = 1.0;

ShadowMap with_settings(const ShadowSettings& s) {
    ShadowMap m;
    m.resolution = s.resolution;
    m.radius = s.lookup_radius();
    m.bias = static_cast<float>(s.bias);
    m.slope_bias = static_cast<float>(s.slope_bias);
    m.normal_offset = static_cast<float>(s.normal_offset);
    return m;
}

// A unit basis (right, up) around unit `forward`, rounded to float like everything the lookup
// reads.
void basis(const glm::dvec3& forward, glm::vec3& f, glm::vec3& r, glm::vec3& u) {
    const glm::dvec3 hint = std::abs(forward.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, hint));
    const glm::dvec3 up = glm::cross(right, forward);
    f = glm::vec3(forward);
    r = glm::vec3(right);
    u = glm::vec3(up);
}

// The rasterizer's view of map `m` (its float frame, as doubles), face axes given.
DepthView view_of(const ShadowMap& m, const glm::vec3& right, const glm::vec3& up,
                  const glm::vec3& forward) {
    DepthView v;
    v.eye = glm::dvec3(m.origin);
    v.right = glm::dvec3(right);
    v.up = glm::dvec3(up);
    v.forward = glm::dvec3(forward);
    v.scale = m.scale;
    v.resolution = m.resolution;
    return v;
}

// The depth array of a map of n texels: `reuse`'s memory when there is one (a previous frame's
// map of the same light: its pages are already mapped, so a frame does not fault in and clear
// megabytes of fresh memory before the rasterizer overwrites every texel anyway), else new.
std::vector<float> depth_storage(std::size_t n, std::vector<float>* reuse) {
    std::vector<float> d;
    if (reuse) d.swap(*reuse);
    d.resize(n);
    return d;
}

std::array<glm::dvec3, 8> corners(const Bounds& b) {
    std::array<glm::dvec3, 8> c;
    for (int k = 0; k < 8; ++k)
        c[k] = glm::dvec3((k & 1) ? b.max.x : b.min.x, (k & 2) ? b.max.y : b.min.y,
                          (k & 4) ? b.max.z : b.min.z);
    return c;
}

}  // namespace

bool scene_has_shadows(const Scene& scene) {
    for (const Light& l : scene.lights)
        if (l.shadowed()) return true;
    return false;
}

ShadowMap perspective_shadow_map(const Scene& scene, const glm::dvec3& position,
                                 const glm::dvec3& direction, double half_angle_deg,
                                 const ShadowSettings& settings, const RasterOptions& options,
                                 std::vector<float>* reuse) {
    ShadowMap m = with_settings(settings);
    m.kind = ShadowMap::Kind::Perspective;
    m.origin = glm::vec3(position);
    basis(glm::normalize(direction), m.forward, m.right, m.up);
    m.scale = static_cast<float>(0.5 * m.resolution / std::tan(glm::radians(half_angle_deg)));
    m.depth = depth_storage(static_cast<std::size_t>(m.resolution) * m.resolution, reuse);
    rasterize_depth_into(scene, view_of(m, m.right, m.up, m.forward), m.depth.data(), options);
    return m;
}

ShadowMap cube_shadow_map(const Scene& scene, const glm::dvec3& position,
                          const ShadowSettings& settings, const RasterOptions& options,
                          std::vector<float>* reuse) {
    ShadowMap m = with_settings(settings);
    m.kind = ShadowMap::Kind::Cube;
    m.faces = 6;
    m.origin = glm::vec3(position);
    m.scale = 0.5f * static_cast<float>(m.resolution);  // 90° faces: tan(45°) = 1
    const size_t face_texels = static_cast<size_t>(m.resolution) * m.resolution;
    m.depth = depth_storage(6 * face_texels, reuse);
    for (int f = 0; f < 6; ++f) {
        glm::vec3 r, u, fw;
        cube_face_axes(f, r, u, fw);
        rasterize_depth_into(scene, view_of(m, r, u, fw), m.depth.data() + f * face_texels,
                             options);
    }
    cube_face_axes(0, m.right, m.up, m.forward);
    return m;
}

// The map covers, across the light's direction, the scene's bounds intersected with the camera's
// view (the eye and the far corners of its frustum, as far as the farthest corner of the bounds),
// and along it the whole scene (every caster), with a margin of 2% and the filter's reach.
ShadowMap orthographic_shadow_map(const Scene& scene, const glm::dvec3& direction,
                                  const ShadowSettings& settings, bool fit_camera,
                                  const RasterOptions& options, std::vector<float>* reuse) {
    ShadowMap m = with_settings(settings);
    m.kind = ShadowMap::Kind::Orthographic;
    basis(glm::normalize(direction), m.forward, m.right, m.up);
    const glm::dvec3 R(m.right), U(m.up), F(m.forward);
    glm::dvec3 lo(1e300), hi(-1e300);
    const Bounds b = scene.bounds;
    if (b.empty) {
        lo = glm::dvec3(-1.0);
        hi = glm::dvec3(1.0);
    } else {
        for (const glm::dvec3& c : corners(b)) {
            const glm::dvec3 l(glm::dot(c, R), glm::dot(c, U), glm::dot(c, F));
            lo = glm::min(lo, l);
            hi = glm::max(hi, l);
        }
    }
    if (fit_camera && !b.empty) {
        const CameraFrame cf = make_camera_frame(scene.camera);
        double far = 0.0;
        for (const glm::dvec3& c : corners(b))
            far = std::max(far, glm::dot(c - cf.eye, cf.forward));
        if (far > 0.0) {
            glm::dvec3 clo(glm::dot(cf.eye, R), glm::dot(cf.eye, U), 0.0), chi = clo;
            for (int k = 0; k < 4; ++k) {
                const glm::dvec3 p =
                    cf.eye + far * (cf.forward + ((k & 1) ? 1.0 : -1.0) * cf.tan_half_x * cf.right +
                                    ((k & 2) ? 1.0 : -1.0) * cf.tan_half_y * cf.up);
                const glm::dvec3 l(glm::dot(p, R), glm::dot(p, U), 0.0);
                clo = glm::min(clo, l);
                chi = glm::max(chi, l);
            }
            // Across the light only; an empty overlap (the camera sees none of the scene) keeps
            // the bounds.
            const double x0 = std::max(lo.x, clo.x), x1 = std::min(hi.x, chi.x);
            const double y0 = std::max(lo.y, clo.y), y1 = std::min(hi.y, chi.y);
            if (x0 < x1 && y0 < y1) {
                lo.x = x0;
                hi.x = x1;
                lo.y = y0;
                hi.y = y1;
            }
        }
    }
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, 1e-6});
    const double reach = (2.0 + m.radius + settings.normal_offset) / m.resolution;
    const double half = 0.5 * extent * (1.02 + 2.0 * reach);
    const double depth_margin = 0.02 * std::max(hi.z - lo.z, extent) + 1e-6;
    const glm::dvec3 centre =
        R * (0.5 * (lo.x + hi.x)) + U * (0.5 * (lo.y + hi.y)) + F * (lo.z - depth_margin);
    m.origin = glm::vec3(centre);
    m.scale = static_cast<float>(0.5 * m.resolution / half);
    DepthView v = view_of(m, m.right, m.up, m.forward);
    v.orthographic = true;
    v.range =
        (hi.z - lo.z) + 2.0 * depth_margin + std::abs(glm::dot(glm::dvec3(m.origin) - centre, F));
    m.depth = depth_storage(static_cast<std::size_t>(m.resolution) * m.resolution, reuse);
    rasterize_depth_into(scene, v, m.depth.data(), options);
    return m;
}

ShadowMaps build_shadow_maps(const Scene& scene, const RasterOptions& options, ShadowMaps* spare) {
    const Stopwatch clock;
    ShadowMaps out;
    out.per_light.resize(scene.lights.size());
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& light = scene.lights[i];
        if (!light.shadowed()) continue;
        std::vector<ShadowMap>& maps = out.per_light[i];
        // The spare map at light i's next slot, if any.
        const auto reuse = [&]() -> std::vector<float>* {
            if (!spare || i >= spare->per_light.size()) return nullptr;
            std::vector<ShadowMap>& old = spare->per_light[i];
            return maps.size() < old.size() ? &old[maps.size()].depth : nullptr;
        };
        if (const auto* p = light.as<PointLight>()) {
            maps.push_back(
                cube_shadow_map(scene, glm::dvec3(p->position), p->shadow, options, reuse()));
        } else if (const auto* s = light.as<SpotLight>()) {
            if (s->cube_shadow())
                maps.push_back(
                    cube_shadow_map(scene, glm::dvec3(s->position), s->shadow, options, reuse()));
            else
                maps.push_back(perspective_shadow_map(
                    scene, glm::dvec3(s->position), glm::dvec3(s->direction),
                    s->total_width_deg + kSpotMarginDeg, s->shadow, options, reuse()));
        } else if (const auto* d = light.as<DirectionalLight>()) {
            maps.push_back(orthographic_shadow_map(scene, glm::dvec3(d->direction), d->shadow, true,
                                                   options, reuse()));
        } else if (const auto* e = light.as<EnvironmentLight>()) {
            if (e->method == "median-cut" && e->median_cut && e->map && e->scale != 0.0f)
                for (const MedianCutLight& l : *e->median_cut)
                    maps.push_back(orthographic_shadow_map(scene, -l.direction, e->shadow, true,
                                                           options, reuse()));
        }
    }
    out.raster_ms = clock.ms();
    return out;
}

}  // namespace clshade
