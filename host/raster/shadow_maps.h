// clshade — the shadow maps of a scene (SPEC §3.5), rasterized by the host's own rasterizer in
// its depth-only mode (rasterize_depth, host/raster/raster.h): a perspective map for a spot light
// (a cube map when its cone is wider than SpotLight::kMaxPerspectiveShadowDeg), a cube map for a
// point light, an orthographic map for a directional light fitted to the scene's bounds and
// tightened to what the camera sees, and one small orthographic map per light of a median-cut
// environment. docs/shadows.md says how each is framed and how the kernels look them up.
#pragma once

#include "host/raster/raster.h"
#include "loaders/shadow.h"

namespace clshade {

// Whether any light of the scene has "shadows": true.
bool scene_has_shadows(const Scene& scene);

// Every shadowed light's maps, for the scene's camera. Threads: as RasterOptions. `spare`: the
// maps of a previous frame (any scene), whose depth arrays the new maps take over where a light
// index and map slot match (what a frame loop passes, so that it does not allocate megabytes of
// fresh memory a frame); the result does not depend on it.
ShadowMaps build_shadow_maps(const Scene& scene, const RasterOptions& options = {},
                             ShadowMaps* spare = nullptr);

// One map, for tests and benchmarks: a perspective map from `position` along `direction` with
// half-angle `half_angle_deg`, a cube map around `position`, or an orthographic map along
// `direction` fitted to the scene (and to its camera's view when `fit_camera`). `reuse`: an
// array whose memory the map's depth takes over (build_shadow_maps' spare).
ShadowMap perspective_shadow_map(const Scene& scene, const glm::dvec3& position,
                                 const glm::dvec3& direction, double half_angle_deg,
                                 const ShadowSettings& settings, const RasterOptions& options = {},
                                 std::vector<float>* reuse = nullptr);
ShadowMap cube_shadow_map(const Scene& scene, const glm::dvec3& position,
                          const ShadowSettings& settings, const RasterOptions& options = {},
                          std::vector<float>* reuse = nullptr);
ShadowMap orthographic_shadow_map(const Scene& scene, const glm::dvec3& direction,
                                  const ShadowSettings& settings, bool fit_camera = true,
                                  const RasterOptions& options = {},
                                  std::vector<float>* reuse = nullptr);

}  // namespace clshade
