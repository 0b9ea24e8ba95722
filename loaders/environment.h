// clshade — environment maps: the latitude-longitude images of SPEC §3.3, loaded, checked and
// (optionally) reduced to the scene's "resolution" with a power-preserving area filter.
//
// What this file decides (docs/environment.md has the long form):
//   - Any image OpenImageIO reads. 8- and 16-bit integer images are sRGB-decoded, float images
//     are taken as linear; grey images are replicated to RGB; alpha and extra channels are ignored.
//   - NaN or infinite texels are errors naming the texel. Negative texels are errors when they are
//     below −0.1 × the channel's mean; milder negatives (the ringing of lossy EXR compression:
//     Blender's studio lights hold texels down to −0.004) are clamped to 0, with one warning.
//   - A map that is not 2:1 is warned about and still mapped per SPEC §3.3 (θ over the rows, φ
//     over the columns, whatever the aspect).
//   - "resolution": [W, H] reduces the map to W×H; W and H must not exceed the image's. The filter
//     is area-weighted and conserves power exactly in SPEC §3.3's measure: texel t of the reduced
//     map is L_t = Σ_s f_st · L_s · Δω_s / Δω_t, f_st the fraction of source texel s (in u, v)
//     that lies inside t, so Σ_t L_t·Δω_t = Σ_s L_s·Δω_s per channel, to float rounding.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace clshade {

struct EnvironmentLight;
class AssetCache;

// A latitude-longitude radiance map, row 0 at the top (θ = 0, +Y), linear RGB.
struct EnvironmentMap {
    std::string path;                       // the image file
    int width = 0, height = 0;              // the map as shaded (after "resolution")
    int image_width = 0, image_height = 0;  // the file's own size
    std::vector<float> rgb;                 // width·height·3, row-major

    const float* texel(int i, int j) const {
        return &rgb[(static_cast<size_t>(j) * width + i) * 3];
    }
};

// An environment image as its file holds it, before any scene uses it: decoded to linear RGB at
// full size, texels checked, mild negatives clamped. Nothing here depends on the scene that names
// the image, so one decode can serve every scene (loaders/asset_cache.h).
struct EnvironmentImage {
    std::string path;
    std::shared_ptr<const EnvironmentMap> map;  // null when `error` is set
    std::string error;   // what is wrong with the image; load_environment adds scene and place
    size_t clamped = 0;  // slightly negative values that were clamped to 0
    double most_negative = 0;  // the lowest of them
};
// Reads and checks `path`. Problems with the file go into `error`, not an exception.
EnvironmentImage decode_environment_image(const std::string& path);

// Reads the image, checks its texels and applies the light's resolution. `scene_file` and `place`
// ("lights[2]") name the error's origin: InputError(scene_file, place + ".image" or
// ".resolution", ...). Warnings (not 2:1, clamped negatives) are appended to `warnings`.
// With a cache, the decoded image and the reduced map come from it (shared with other scenes);
// the result, errors and warnings are the same as without.
std::shared_ptr<const EnvironmentMap> load_environment(const std::string& scene_file,
                                                       const std::string& place,
                                                       const EnvironmentLight& light,
                                                       std::vector<std::string>& warnings,
                                                       AssetCache* cache = nullptr);

// The power-preserving area-weighted reduction (see the file comment); W ≤ map.width, H ≤
// map.height, both ≥ 1. Exposed for tests.
EnvironmentMap reduce_environment(const EnvironmentMap& map, int W, int H);

// Σ L·Δω per channel over the map, in SPEC §3.3's measure (double precision). For tests and docs.
void environment_power(const EnvironmentMap& map, double out_rgb[3]);

}  // namespace clshade
