// clshade — the reference's own building blocks (internal to reference/): the camera ray, the
// terms of SPEC §3.2, and the shading context every light type's reference_contribution gets.
// Written from SPEC.md alone; nothing here is shared with kernels/ or host/.
#pragma once

#include <glm/glm.hpp>

#include "loaders/scene.h"
#include "reference/reference.h"

namespace clshade::reference {

// What a light's contribution needs besides the surface point: Ks as used (0 for illum 1) and
// the specular model.
struct Shading {
    glm::dvec3 Ks;
    SpecularModel model = SpecularModel::BlinnPhong;
    // Shadows (SPEC §3.5): how, and which scene light is being evaluated.
    const Shadowing* shadowing = nullptr;
    size_t light_index = 0;
    bool* mismatch = nullptr;  // Compare: set where |V − V_exact| > 0.5 for a contributing light
};

inline glm::dvec3 d3(const glm::vec3& v) { return glm::dvec3(v); }

// SPEC §1: the camera ray of pixel (x, y) through its centre.
struct Ray {
    glm::dvec3 origin;
    glm::dvec3 dir;  // unit
};
Ray camera_ray(const Camera& cam, int x, int y);

// contribution = E ∘ (Kd · max(0, N·vL) + Ks · S) for unit vL and incident E (SPEC §3.2); 0 where
// N·vL ≤ 0.
glm::dvec3 light_contribution(const SurfacePoint& s, const Shading& sh, const glm::dvec3& vL,
                              const glm::dvec3& E);

// light_contribution times the light's visibility V (SPEC §3.5) when `shadowed`: the lookup of
// its map number `sub` (shadow_map_visibility) or the exact V along vL over `distance`
// (infinity: a directional light), as sh.shadowing says; V is evaluated only where the
// contribution is not 0.
glm::dvec3 shadowed_contribution(const SurfacePoint& s, const Shading& sh, bool shadowed,
                                 size_t sub, const glm::dvec3& vL, const glm::dvec3& E,
                                 double distance);

// S of SPEC §3.2 for the model (Blinn-Phong or Phong) toward unit vL; 0 where N·vL ≤ 0.
double specular_lobe(const SurfacePoint& s, SpecularModel model, const glm::dvec3& vL);

// glTF KHR_lights_punctual range window: max(min(1 − (d/range)⁴, 1), 0); range ≤ 0: 1.
double range_window(double d, double range);

// What a camera ray along unit d that hits nothing sees of a visible environment light.
glm::dvec3 environment_seen(const EnvironmentLight& l, const glm::dvec3& d);

}  // namespace clshade::reference
