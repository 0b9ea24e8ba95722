// clshade — environment maps (SPEC §3.3): loading, texel checks, the power-preserving reduction.
#include "loaders/environment.h"
#include "common/math.h"

#include <cmath>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "common/errors.h"
#include "loaders/asset_cache.h"
#include "loaders/scene.h"

namespace clshade {

namespace {

// The largest map read: 8192 × 4096 texels (384 MiB as float RGB). Larger maps are rejected
// rather than risking an out-of-memory abort.
constexpr long long kMaxTexels = 8192LL * 4096;
// Negative texels above −kNegativeFraction × the channel's mean are lossy-compression ringing
// and clamped to 0; below it they are an error (see environment.h).
constexpr double kNegativeFraction = 0.1;

// SPEC §3.3: Δω of row j of an H-row map is (2π/W)(π/H)·sinθ_j, θ_j = π(j+0.5)/H.
double row_solid_angle(int j, int W, int H) {
    const double theta = kPi * (j + 0.5) / H;
    return (2.0 * kPi / W) * (kPi / H) * std::sin(theta);
}

double srgb_decode(double v) {  // IEC 61966-2-1
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

const char* channel_name(int c) { return c == 0 ? "R" : c == 1 ? "G" : "B"; }

// What is wrong with an image, before a scene file and place are put in front of it.
struct BadImage {
    std::string what;
};

EnvironmentMap read_image(const std::string& path) {
    using OIIO::ImageInput;
    using OIIO::TypeDesc;
    std::unique_ptr<ImageInput> in = ImageInput::open(path);
    if (!in) {
        std::string why = OIIO::geterror();
        if (why.empty()) why = "not an image OpenImageIO can read";
        throw BadImage{"cannot read the environment image " + path + ": " + why};
    }
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw BadImage{"the environment image " + path + " has no pixels"};
    if (static_cast<long long>(spec.width) * spec.height > kMaxTexels)
        throw BadImage{"the environment image " + path + " is " + std::to_string(spec.width) + "x" +
                       std::to_string(spec.height) + ", more than the " +
                       std::to_string(kMaxTexels) +
                       " texels (8192x4096) clshade reads; reduce it first, e.g. `oiiotool " +
                       path + " --resize 8192x4096 -o smaller.exr`"};
    const int nch = spec.nchannels;
    std::vector<float> data(static_cast<size_t>(spec.width) * spec.height * nch);
    if (!in->read_image(0, 0, 0, nch, TypeDesc::FLOAT, data.data())) {
        std::string why = in->geterror();
        throw BadImage{"cannot decode the environment image " + path + ": " + why};
    }
    // Integer images hold sRGB-encoded values; float and half images hold linear radiance.
    const bool encoded =
        spec.format.basetype == TypeDesc::UINT8 || spec.format.basetype == TypeDesc::UINT16;
    EnvironmentMap m;
    m.path = path;
    m.width = m.image_width = spec.width;
    m.height = m.image_height = spec.height;
    m.rgb.resize(static_cast<size_t>(spec.width) * spec.height * 3);
    const size_t texels = static_cast<size_t>(spec.width) * spec.height;
    // A grey (1-channel) or grey+alpha (2-channel) image replicates its first channel.
    const int colour_channels = nch >= 3 ? 3 : 1;
    for (size_t p = 0; p < texels; ++p)
        for (int c = 0; c < 3; ++c) {
            const float v = data[p * nch + (colour_channels == 3 ? c : 0)];
            m.rgb[p * 3 + c] = encoded ? static_cast<float>(srgb_decode(v)) : v;
        }
    return m;
}

// NaN/inf: an error naming the texel. Negatives: see kNegativeFraction; the clamped ones are
// counted in `image`.
void check_texels(EnvironmentMap& m, EnvironmentImage& image) {
    const size_t texels = static_cast<size_t>(m.width) * m.height;
    double mean[3] = {0, 0, 0};
    for (size_t p = 0; p < texels; ++p)
        for (int c = 0; c < 3; ++c) {
            const float v = m.rgb[p * 3 + c];
            if (!std::isfinite(v)) {
                std::ostringstream what;
                what << "the environment image " << m.path << " has a"
                     << (std::isnan(v) ? " NaN" : "n infinite") << " value in channel "
                     << channel_name(c) << " of texel (" << p % m.width << ", " << p / m.width
                     << ") (column, row from the top)";
                throw BadImage{what.str()};
            }
            mean[c] += v;
        }
    for (double& v : mean) v /= static_cast<double>(texels);
    size_t clamped = 0;
    double most_negative = 0;
    for (size_t p = 0; p < texels; ++p)
        for (int c = 0; c < 3; ++c) {
            float& v = m.rgb[p * 3 + c];
            if (!(v < 0.0f)) continue;
            if (v < -kNegativeFraction * std::max(mean[c], 0.0)) {
                std::ostringstream what;
                what << "the environment image " << m.path << " has a negative value " << v
                     << " in channel " << channel_name(c) << " of texel (" << p % m.width << ", "
                     << p / m.width << ") (column, row from the top); radiance must be >= 0";
                throw BadImage{what.str()};
            }
            most_negative = std::min(most_negative, static_cast<double>(v));
            v = 0.0f;
            ++clamped;
        }
    image.clamped = clamped;
    image.most_negative = most_negative;
}

// For each target cell along one axis: the source cells that overlap it and the fraction of each
// source cell inside it.
struct Overlap {
    int source;
    double fraction;
};
std::vector<std::vector<Overlap>> overlaps(int source_n, int target_n) {
    std::vector<std::vector<Overlap>> out(target_n);
    for (int t = 0; t < target_n; ++t) {
        // Target cell t spans [t/target_n, (t+1)/target_n); in source units [a, b).
        const double a = static_cast<double>(t) * source_n / target_n;
        const double b = static_cast<double>(t + 1) * source_n / target_n;
        for (int s = static_cast<int>(std::floor(a)); s < source_n && s < b; ++s) {
            const double lo = std::max(a, static_cast<double>(s));
            const double hi = std::min(b, static_cast<double>(s + 1));
            if (hi > lo) out[t].push_back({s, hi - lo});
        }
    }
    return out;
}

}  // namespace

EnvironmentMap reduce_environment(const EnvironmentMap& map, int W, int H) {
    EnvironmentMap out;
    out.path = map.path;
    out.image_width = map.image_width;
    out.image_height = map.image_height;
    out.width = W;
    out.height = H;
    out.rgb.assign(static_cast<size_t>(W) * H * 3, 0.0f);
    const auto cols = overlaps(map.width, W);
    const auto rows = overlaps(map.height, H);
    std::vector<double> acc(static_cast<size_t>(W) * 3);
    for (int tj = 0; tj < H; ++tj) {
        std::fill(acc.begin(), acc.end(), 0.0);
        for (const Overlap& r : rows[tj]) {
            const double row_weight = r.fraction * row_solid_angle(r.source, map.width, map.height);
            for (int ti = 0; ti < W; ++ti)
                for (const Overlap& c : cols[ti]) {
                    const float* L = map.texel(c.source, r.source);
                    const double w = row_weight * c.fraction;
                    for (int k = 0; k < 3; ++k) acc[ti * 3 + k] += w * L[k];
                }
        }
        const double target_dw = row_solid_angle(tj, W, H);
        for (int ti = 0; ti < W; ++ti)
            for (int k = 0; k < 3; ++k)
                out.rgb[(static_cast<size_t>(tj) * W + ti) * 3 + k] =
                    static_cast<float>(acc[ti * 3 + k] / target_dw);
    }
    return out;
}

void environment_power(const EnvironmentMap& map, double out_rgb[3]) {
    out_rgb[0] = out_rgb[1] = out_rgb[2] = 0.0;
    for (int j = 0; j < map.height; ++j) {
        const double dw = row_solid_angle(j, map.width, map.height);
        for (int i = 0; i < map.width; ++i)
            for (int k = 0; k < 3; ++k) out_rgb[k] += map.texel(i, j)[k] * dw;
    }
}

EnvironmentImage decode_environment_image(const std::string& path) {
    EnvironmentImage image;
    image.path = path;
    try {
        EnvironmentMap m = read_image(path);
        check_texels(m, image);
        image.map = std::make_shared<const EnvironmentMap>(std::move(m));
    } catch (const BadImage& bad) {
        image.error = bad.what;
        image.clamped = 0;
        image.most_negative = 0;
    }
    return image;
}

std::shared_ptr<const EnvironmentMap> load_environment(const std::string& scene_file,
                                                       const std::string& place,
                                                       const EnvironmentLight& light,
                                                       std::vector<std::string>& warnings,
                                                       AssetCache* cache) {
    const std::string image_at = place + ".image";
    const std::shared_ptr<const EnvironmentImage> image =
        cache ? cache->environment_image(light.image)
              : std::make_shared<const EnvironmentImage>(decode_environment_image(light.image));
    if (!image->error.empty()) throw InputError(scene_file, image_at, image->error);
    if (image->clamped > 0) {
        std::ostringstream w;
        w << scene_file << ": " << image_at << ": " << image->clamped
          << " slightly negative values in " << image->path << " (down to " << image->most_negative
          << ", compression ringing) were clamped to 0";
        warnings.push_back(w.str());
    }
    const EnvironmentMap& m = *image->map;
    if (light.env_width > 0 || light.env_height > 0) {
        const std::string at = place + ".resolution";
        if (light.env_width > m.width || light.env_height > m.height)
            throw InputError(
                scene_file, at,
                std::to_string(light.env_width) + "x" + std::to_string(light.env_height) +
                    " is larger than the image " + light.image + " (" + std::to_string(m.width) +
                    "x" + std::to_string(m.height) + "); a resolution may only reduce the map");
        if (light.env_width < 1 || light.env_height < 1)
            throw InputError(scene_file, at, "both sides must be at least 1");
        if (light.env_width != 2 * light.env_height)
            warnings.push_back(scene_file + ": " + at + ": " + std::to_string(light.env_width) +
                               "x" + std::to_string(light.env_height) +
                               " is not 2:1; mapped per SPEC 3.3 all the same");
        if (light.env_width != m.width || light.env_height != m.height)
            return cache ? cache->reduced_environment(image, light.env_width, light.env_height)
                         : std::make_shared<const EnvironmentMap>(
                               reduce_environment(m, light.env_width, light.env_height));
    } else if (m.width != 2 * m.height) {
        warnings.push_back(scene_file + ": " + image_at + ": the environment image " + light.image +
                           " is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                           ", not 2:1 (latitude-longitude); mapped per SPEC 3.3 all the same");
    }
    return image->map;
}

}  // namespace clshade
