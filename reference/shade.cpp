// clshade — the scalar reference shader (SPEC §1, §3.1, §3.2), double precision.
//
// Written from SPEC.md alone and deliberately plain: one function per term (model.cpp), one file
// per light type (lights/<type>.cpp, each light's `reference_contribution`), each citing where
// its formula comes from. It shares no code with kernels/ or host/ (not even
// the camera): a shared bug would pass every validation, so the two sides are derived apart.
//
// Choices where SPEC is silent (documented here and in the report to the kernel side):
//   - Camera `up` parallel to the view direction: the hint is replaced by +Z (or +X if the view is
//     along Z), so the basis is still right-handed and finite.
//   - A point/spot light exactly at P (d = 0) contributes nothing (vL is undefined there).
//   - A zero light direction (spot D, directional direction) contributes nothing. The loader
//     rejects these as bad input (SPEC §2); this only keeps the reference NaN-free.
//   - S = 0 whenever its base max(0, ·) is 0, even for Ns = 0 (so 0^0 never yields 1).
//   - A pixel whose ray misses its triangle by a rounding margin (the rasterizer snaps vertices
//     to 1/4096 pixel, so at grazing angles a covered centre's exact ray can pass just outside)
//     uses the ray's intersection with the triangle's plane, barycentrics unclamped: P stays on
//     the pixel's ray and N extends linearly. A ray parallel to the plane (|cos| < 1e-6), a hit
//     behind the eye, or a degenerate triangle uses the centroid. (docs/design.md, "Surface
//     point"; the kernels follow the same convention.)
#include "reference/reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/parallel.h"
#include "reference/model.h"

namespace clshade::reference {

namespace {

// A pixel that sees no geometry: the sum of the visible environments, else the background.
glm::dvec3 background_seen(const Scene& scene, int x, int y) {
    const glm::dvec3 d = camera_ray(scene.camera, x, y).dir;
    bool any = false;
    glm::dvec3 L(0.0);
    for (const Light& light : scene.lights)
        if (const auto* l = light.as<EnvironmentLight>(); l && l->visible && l->map) {
            L += environment_seen(*l, d);
            any = true;
        }
    return any ? L : d3(scene.background);
}

}  // namespace

// L = Ka ∘ Ia + Ke + Σ contributions; illum 0: L = Kd; illum 1: Ks taken as 0; any other illum
// as 2 (SPEC §3.2).
glm::dvec3 radiance(const SurfacePoint& s, const Scene& scene, const Shadowing& shadowing,
                    bool* mismatch) {
    if (s.illum == 0) return s.Kd;
    Shading sh{s.illum == 1 ? glm::dvec3(0.0) : s.Ks, scene.specular};
    sh.shadowing = &shadowing;
    sh.mismatch = mismatch;
    glm::dvec3 L = s.Ka * d3(scene.ambient) + s.Ke;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        sh.light_index = i;
        L += std::visit([&](const auto& light) { return light.reference_contribution(s, sh); },
                        scene.lights[i].params);
    }
    return L;
}

Image shade(const Scene& scene, const VisibilityBuffer& vis, int threads,
            const Shadowing& shadowing) {
    if (vis.width != scene.camera.width || vis.height != scene.camera.height)
        throw std::invalid_argument("reference: visibility buffer is " + std::to_string(vis.width) +
                                    "x" + std::to_string(vis.height) + " but the camera is " +
                                    std::to_string(scene.camera.width) + "x" +
                                    std::to_string(scene.camera.height));
    if (vis.prim.size() != static_cast<size_t>(vis.width) * vis.height)
        throw std::invalid_argument("reference: visibility buffer size does not match its extent");

    Image img;
    img.width = vis.width;
    img.height = vis.height;
    img.rgb.assign(static_cast<size_t>(vis.width) * vis.height * 3, 0.0);
    img.covered.assign(static_cast<size_t>(vis.width) * vis.height, 0);

    const glm::dvec3 background = d3(scene.background);
    bool visible_environment = false;
    for (const Light& light : scene.lights)
        if (const auto* l = light.as<EnvironmentLight>())
            visible_environment |= l->visible && l->map != nullptr;
    // Every pixel depends only on its own inputs, so any split over threads gives the same bits.
    auto shade_rows = [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < vis.width; ++x) {
                const size_t i = static_cast<size_t>(y) * vis.width + x;
                const std::uint32_t prim = vis.prim[i];
                glm::dvec3 L = background;
                if (prim == VisibilityBuffer::kMiss) {
                    if (visible_environment) L = background_seen(scene, x, y);
                } else {
                    L = radiance(surface_point(scene, x, y, prim), scene, shadowing);
                    img.covered[i] = 1;
                }
                img.rgb[3 * i + 0] = L.r;
                img.rgb[3 * i + 1] = L.g;
                img.rgb[3 * i + 2] = L.b;
            }
        }
    };

    const int n = std::max(1, std::min(resolve_threads(threads), vis.height));
    // Row bands, one a thread; a failure is rethrown lowest band first (deterministic).
    parallel_run(n, [&](int t) {
        shade_rows(static_cast<int>(static_cast<long long>(vis.height) * t / n),
                   static_cast<int>(static_cast<long long>(vis.height) * (t + 1) / n));
    });
    return img;
}

}  // namespace clshade::reference
