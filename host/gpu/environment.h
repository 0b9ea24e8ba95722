// clshade — environment lights on the kernel path (SPEC §3.3; docs/environment.md).
//
// The shade kernel has no environment code of its own: an environment light becomes entries of
// its directional-light loop. "exact" turns every texel of non-zero radiance into one
// ClsDirectionalLight (vL = ω, E = scale·L·Δω), which is SPEC §3.3 term by term. "median-cut"
// (Debevec 2005) first partitions the map into K regions of equal energy and turns each region into
// one light along the region's irradiance vector M = Σ lum(L)·Δω·ω, carrying its power
// scale·Σ L·Δω times its concentration |M|/lum(Σ L·Δω) (see median_cut_lights).
#pragma once

#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "host/gpu/gpu_types.h"
#include "loaders/environment.h"
#include "loaders/scene.h"

namespace clshade {

struct ShadedImage;

// SPEC §3.3: the unit direction ω of texel (i, j) of a W × H map, rotation in radians.
glm::dvec3 environment_texel_direction(int i, int j, int W, int H, double rotation);

// The directional lights one environment light becomes, per its method; appended to `out`.
void append_environment_lights(const Light& light, std::vector<ClsDirectionalLight>& out);

// Median cut (Debevec, "A Median Cut Algorithm for Light Probe Sampling", SIGGRAPH 2005 poster):
// the region of most energy (luminance·Δω) is split across its angularly longer side where its
// energy is halved, until there are K regions or none can be split. Returns one light per region
// of non-zero energy.
std::vector<ClsDirectionalLight> median_cut_lights(const EnvironmentMap& map, double rotation,
                                                   double scale, int K);

// Fills the uncovered pixels of `img` with what the camera sees of the visible environment
// lights (bilinear in the view direction; their sum when several are visible). Leaves the
// background colour where no environment light is visible.
void fill_environment_background(const Scene& scene, ShadedImage& img);

// True when some environment light uses a method other than "exact".
bool has_fast_environment(const Scene& scene);

// The same scene with every environment light's method set to "exact".
Scene with_exact_environment(const Scene& scene);

// The fast-vs-exact error block of `clshade validate` (docs/environment.md): per covered pixel
// rel = max over channels of |f − e| / max(|e|, 1e-3·max_e), its mean and 99th percentile over
// all covered pixels, per Ns range ([0, 10), [10, 100), [100, ∞)) and over diffuse-dominated
// pixels (ΣKs ≤ 0.1·ΣKd). `exact` must carry the Ns, Kd and Ks AOVs.
nlohmann::json fast_vs_exact_errors(const ShadedImage& fast, const ShadedImage& exact);

}  // namespace clshade
