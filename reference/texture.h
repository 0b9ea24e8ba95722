// clshade — the reference's texture maps (SPEC §3.6): the pixel footprint and the filtered
// lookup, in double precision (reference/texture.cpp; docs/textures.md).
#pragma once

#include <glm/glm.hpp>

#include "loaders/scene.h"

namespace clshade {
struct Texture;
}

namespace clshade::reference {

// A pixel's texture coordinates and their differences to the neighbouring pixels' (x+1, y) and
// (x, y+1), whose rays meet the same triangle's plane. `bounded` is false where one of the three
// rays does not meet the plane in front of the eye (the footprint is then unbounded).
struct Footprint {
    glm::dvec2 uv{0.0}, duv_dx{0.0}, duv_dy{0.0};
    // Where the neighbouring pixels' rays meet the plane, less where the pixel's own ray does.
    glm::dvec3 dp_dx{0.0}, dp_dy{0.0};
    bool bounded = false;
};

// The footprint of pixel (x, y) on triangle `tri`, whose vertex texture coordinates are given;
// `uv` is the texture coordinate at the surface point's barycentrics `b`.
Footprint pixel_footprint(const Scene& scene, int x, int y, const Triangle& tri,
                          const glm::dvec3& b);

// The map filtered over the footprint (RGBA; scalar maps repeat their value in RGB).
glm::dvec4 sample_texture(const Texture& tex, const TextureMap& map, const Footprint& fp,
                          TextureFilter filter);

// The material's `norm` and `bump` maps applied to N, the unit normal of SPEC §3.1 before its
// two-sided flip (docs/textures.md, "Normal and bump maps"): the normal map in the triangle's
// tangent frame first, then the bump map's height differences over the footprint. N where the
// material has neither (or the face has no usable tangent frame or footprint).
glm::dvec3 perturbed_normal(const Scene& scene, const Triangle& tri, const Material& m,
                            const Footprint& fp, const glm::dvec3& N);

}  // namespace clshade::reference
