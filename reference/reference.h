// clshade — the scalar reference shader: plain C++, double precision, written from SPEC §3 alone.
// It shares no shading code with kernels/: a bug there must not be a bug here.
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "loaders/scene.h"
#include "loaders/shadow.h"
#include "loaders/visibility.h"

namespace clshade::reference {

// SPEC §3.5's exact visibility: Embree occlusion rays (rtcOccluded1) over the scene's triangles,
// the segment's ends moved inward by 1e-4 × the scene's bounding-box diagonal (reference/
// shadows.cpp). Thread-safe after construction.
class ExactVisibility {
public:
    explicit ExactVisibility(const Scene& scene);
    ~ExactVisibility();
    ExactVisibility(const ExactVisibility&) = delete;
    ExactVisibility& operator=(const ExactVisibility&) = delete;
    // 1 when the segment from P toward unit vL, `distance` long (infinity: a directional light's
    // ray), meets no triangle, else 0.
    double visibility(const glm::dvec3& P, const glm::dvec3& vL, double distance) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// How the reference treats the "shadows": true lights: not at all (Off: SPEC §3.5's V = 1, the
// local model), with the shadow-map lookup of docs/shadows.md from the same map data as the
// kernels (Maps), with the exact V (Exact), or the lookup while counting where the two differ
// (Compare: for visibility_mismatch).
struct Shadowing {
    enum class Mode { Off, Maps, Exact, Compare };
    Mode mode = Mode::Off;
    const ShadowMaps* maps = nullptr;        // Maps, Compare
    const ExactVisibility* exact = nullptr;  // Exact, Compare
};

// docs/shadows.md's lookup, written from that page: V ∈ [0, 1] of `map` at P with shading normal
// N (flipped toward the eye) toward unit vL.
double shadow_map_visibility(const ShadowMap& map, const glm::dvec3& P, const glm::dvec3& N,
                             const glm::dvec3& vL);

// One shading point, as SPEC §3.1 defines it.
struct SurfacePoint {
    glm::dvec3 P;  // world position
    glm::dvec3 N;  // unit shading normal, already flipped so that N·V >= 0
    glm::dvec3 V;  // unit direction to the eye
    glm::dvec3 Ka, Kd, Ks, Ke;
    double Ns = 1.0;
    int illum = 2;
    glm::dvec2 uv{0.0};  // the texture coordinates (SPEC §3.6); 0 for a face without `vt`
};

// L at one surface point for the scene's lights, ambient and specular model (SPEC §3.2, §3.3).
// With `mismatch` (Shadowing::Compare), it is set when some shadowed light that contributes
// here has |V − V_exact| > 0.5.
glm::dvec3 radiance(const SurfacePoint& s, const Scene& scene, const Shadowing& shadowing = {},
                    bool* mismatch = nullptr);

// The surface point of pixel (x, y), hit by triangle `prim` (SPEC §3.1).
SurfacePoint surface_point(const Scene& scene, int x, int y, std::uint32_t prim);

struct Image {
    int width = 0, height = 0;
    std::vector<double> rgb;             // width*height*3, linear
    std::vector<unsigned char> covered;  // 1 where a triangle covers the pixel centre
};

// Shades every pixel of the visibility buffer; uncovered pixels get the background colour.
Image shade(const Scene& scene, const VisibilityBuffer& vis, int threads = 0,
            const Shadowing& shadowing = {});

// SPEC §6's visibility_mismatch: over covered pixels, how many have a shadowed light that
// contributes there (N·vL > 0, E ≠ 0) with |V − V_exact| > 0.5.
struct VisibilityMismatch {
    size_t covered = 0, mismatched = 0;
    double fraction() const { return covered ? double(mismatched) / double(covered) : 0.0; }
};
VisibilityMismatch visibility_mismatch(const Scene& scene, const VisibilityBuffer& vis,
                                       const ShadowMaps& maps, const ExactVisibility& exact,
                                       int threads = 0);

}  // namespace clshade::reference
