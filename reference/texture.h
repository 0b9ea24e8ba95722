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
    bool bounded = false;
};

// The footprint of pixel (x, y) on triangle `tri`, whose vertex texture coordinates are given;
// `uv` is the texture coordinate at the surface point's barycentrics `b`.
Footprint pixel_footprint(const Scene& scene, int x, int y, const Triangle& tri,
                          const glm::dvec3& b);

// The map filtered over the footprint (RGBA; scalar maps repeat their value in RGB).
glm::dvec4 sample_texture(const Texture& tex, const TextureMap& map, const Footprint& fp,
                          TextureFilter filter);

}  // namespace clshade::reference
