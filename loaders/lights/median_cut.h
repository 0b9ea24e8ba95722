// clshade — median cut (Debevec, "A Median Cut Algorithm for Light Probe Sampling", SIGGRAPH 2005
// poster): an environment map as K directional lights.
//
// The region of most energy (luminance·Δω) is split across its angularly longer side where its
// energy is halved, until there are K regions or none can be split. Each region becomes one
// light along its irradiance vector M = Σ lum(L)·Δω·ω, carrying the region's power
// scale·Σ L·Δω times its concentration |M|/lum(Σ L·Δω) (docs/environment.md).
//
// The result is data, computed once at load (loaders/lights/environment.cpp): the kernels' packing
// turns it into directional-light records and the reference evaluates it with its own
// directional-light code, so `validate` checks the kernel against the same approximation.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace clshade {

struct EnvironmentMap;

struct MedianCutLight {
    glm::dvec3 direction;  // unit vL, toward the light (world space, rotation applied)
    glm::dvec3 E;          // incident radiance·solid angle, RGB, scale applied
};

// SPEC §3.3: the unit direction ω of texel (i, j) of a W × H map, rotation in radians.
glm::dvec3 environment_texel_direction(int i, int j, int W, int H, double rotation);

// SPEC §3.3: Δω of a texel in row j of a W × H map.
double environment_texel_solid_angle(int j, int W, int H);

// One light per region of non-zero energy, at most K.
std::vector<MedianCutLight> median_cut_lights(const EnvironmentMap& map, double rotation,
                                              double scale, int K);

}  // namespace clshade
