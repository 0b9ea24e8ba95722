// clshade — environment lights on the kernel path. Their shading needs no code here: an
// environment light packs into directional-light records (host/gpu/lights/environment.cpp). What
// is left is the background: what camera rays that miss the geometry see of a visible map.
#pragma once

#include "loaders/image.h"
#include "loaders/scene.h"

namespace clshade {

// Fills the uncovered pixels of a band (`rows` rows of `width` pixels, rows y0 … of the scene's
// frame; `covered` one byte a pixel, `rgb` three floats) with what the camera sees of the visible
// environment lights (bilinear in the view direction; their sum when several are visible).
// Leaves the background colour where no environment light is visible.
void fill_environment_background(const Scene& scene, int width, int rows,
                                 const unsigned char* covered, float* rgb, int y0);

}  // namespace clshade
