// clshade — the scalar reference shader: plain C++, double precision, written from SPEC §3 alone.
// It shares no shading code with kernels/: a bug there must not be a bug here.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "loaders/scene.h"
#include "loaders/visibility.h"

namespace clshade::reference {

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
glm::dvec3 radiance(const SurfacePoint& s, const Scene& scene);

// The surface point of pixel (x, y), hit by triangle `prim` (SPEC §3.1).
SurfacePoint surface_point(const Scene& scene, int x, int y, std::uint32_t prim);

struct Image {
    int width = 0, height = 0;
    std::vector<double> rgb;             // width*height*3, linear
    std::vector<unsigned char> covered;  // 1 where a triangle covers the pixel centre
};

// Shades every pixel of the visibility buffer; uncovered pixels get the background colour.
Image shade(const Scene& scene, const VisibilityBuffer& vis, int threads = 0);

}  // namespace clshade::reference
