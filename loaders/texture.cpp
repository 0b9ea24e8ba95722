// clshade — texture images and their MIP pyramids (see texture.h; docs/textures.md).
#include "loaders/texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "common/errors.h"
#include "loaders/asset_cache.h"
#include "loaders/scene.h"

namespace clshade {

namespace {

constexpr long long kMaxTexels = 16384LL * 16384;

double srgb_to_linear(double v) {  // IEC 61966-2-1
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// The 1-D box reduction of one row or column of n values into its half (see next_mip_level).
// `get(i)` reads source element i, `put(i, v)` writes result element i.
template <class Get, class Put>
void reduce_line(int n, Get&& get, Put&& put) {
    const int m = std::max(1, n / 2);
    if (n == 1) {
        put(0, get(0));
    } else if (n % 2 == 0) {
        for (int i = 0; i < m; ++i) put(i, 0.5 * (get(2 * i) + get(2 * i + 1)));
    } else {
        const double inv = 1.0 / n;
        for (int i = 0; i < m; ++i)
            put(i, ((m - i) * inv) * get(2 * i) + (m * inv) * get(2 * i + 1) +
                       ((i + 1) * inv) * get(2 * i + 2));
    }
}

// The file's texels as `kind` (4 floats a texel) and the checks of texture.h.
TextureLevel decode(const std::string& path, const OIIO::ImageSpec& spec,
                    const std::vector<float>& data, TextureKind kind, bool srgb) {
    const int nch = spec.nchannels;
    TextureLevel L;
    L.width = spec.width;
    L.height = spec.height;
    const size_t texels = static_cast<size_t>(spec.width) * spec.height;
    L.rgba.resize(texels * 4);
    const int alpha =
        spec.alpha_channel >= 0 ? spec.alpha_channel : (nch == 2 || nch == 4 ? nch - 1 : -1);
    for (size_t p = 0; p < texels; ++p) {
        const float* s = &data[p * nch];
        float* d = &L.rgba[p * 4];
        switch (kind) {
            case TextureKind::Colour:
            case TextureKind::Normal:
                for (int c = 0; c < 3; ++c) {
                    const float v = s[nch >= 3 ? c : 0];
                    d[c] = srgb ? static_cast<float>(srgb_to_linear(v)) : v;
                }
                d[3] = 1.0f;
                break;
            case TextureKind::Scalar:
            case TextureKind::Alpha: {
                const float v = kind == TextureKind::Alpha && alpha >= 0 ? s[alpha] : s[0];
                d[0] = d[1] = d[2] = v;
                d[3] = 1.0f;
                break;
            }
        }
        for (int c = 0; c < 4; ++c) {
            if (!std::isfinite(d[c])) {
                std::ostringstream what;
                what << "the texture has a" << (std::isnan(d[c]) ? " NaN" : "n infinite")
                     << " value at texel (" << p % spec.width << ", " << p / spec.width
                     << ") (column, row from the top)";
                throw InputError(path, "", what.str());
            }
            if (d[c] < 0.0f && kind != TextureKind::Normal) {
                std::ostringstream what;
                what << "the texture has a negative value " << d[c] << " at texel ("
                     << p % spec.width << ", " << p / spec.width << ") (column, row from the top); "
                     << texture_kind_name(kind) << " maps must be >= 0";
                throw InputError(path, "", what.str());
            }
        }
    }
    return L;
}

}  // namespace

const char* texture_kind_name(TextureKind kind) {
    switch (kind) {
        case TextureKind::Colour:
            return "colour";
        case TextureKind::Scalar:
            return "scalar";
        case TextureKind::Alpha:
            return "alpha";
        case TextureKind::Normal:
            return "normal";
    }
    return "?";
}

size_t Texture::bytes() const {
    size_t b = sizeof(Texture) + path.size();
    for (const TextureLevel& l : levels) b += sizeof(TextureLevel) + l.rgba.size() * sizeof(float);
    return b;
}

TextureLevel next_mip_level(const TextureLevel& from) {
    const int W = from.width, H = from.height;
    const int w = std::max(1, W / 2), h = std::max(1, H / 2);
    // Rows first (W -> w), in double, then columns (H -> h); rounded to float once.
    std::vector<double> tmp(static_cast<size_t>(w) * H * 4);
    for (int y = 0; y < H; ++y)
        for (int c = 0; c < 4; ++c)
            reduce_line(
                W,
                [&](int i) { return static_cast<double>(from.rgba[(size_t(y) * W + i) * 4 + c]); },
                [&](int i, double v) { tmp[(size_t(y) * w + i) * 4 + c] = v; });
    TextureLevel to;
    to.width = w;
    to.height = h;
    to.rgba.resize(static_cast<size_t>(w) * h * 4);
    for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c)
            reduce_line(
                H, [&](int j) { return tmp[(size_t(j) * w + x) * 4 + c]; },
                [&](int j, double v) {
                    to.rgba[(size_t(j) * w + x) * 4 + c] = static_cast<float>(v);
                });
    return to;
}

Texture load_texture(const std::string& path, TextureKind kind) {
    using OIIO::ImageInput;
    using OIIO::TypeDesc;
    std::unique_ptr<ImageInput> in = ImageInput::open(path);
    if (!in) {
        std::string why = OIIO::geterror();
        if (why.empty()) why = "not an image OpenImageIO can read";
        throw InputError(path, "", "cannot read the texture: " + why);
    }
    Texture t;
    t.path = path;
    t.kind = kind;
    const OIIO::ImageSpec spec0 = in->spec();
    // Integer images hold sRGB-encoded colour (SPEC §3.6: 8-bit colour maps; 16-bit ones are
    // treated alike, docs/design.md); scalar, alpha and normal maps and float images are linear.
    t.srgb = kind == TextureKind::Colour && (spec0.format.basetype == TypeDesc::UINT8 ||
                                             spec0.format.basetype == TypeDesc::UINT16);
    // The file's own MIP levels, when it has the whole chain (each side halved, down to 1×1).
    std::vector<OIIO::ImageSpec> specs{spec0};
    for (int level = 1; in->seek_subimage(0, level); ++level) specs.push_back(in->spec());
    bool chain = specs.size() > 1;
    for (size_t l = 1; chain && l < specs.size(); ++l) {
        const OIIO::ImageSpec &a = specs[l - 1], &b = specs[l];
        chain = b.nchannels == a.nchannels && b.width == std::max(1, a.width / 2) &&
                b.height == std::max(1, a.height / 2);
    }
    chain = chain && specs.back().width == 1 && specs.back().height == 1;
    const size_t read_levels = chain ? specs.size() : 1;
    for (size_t l = 0; l < read_levels; ++l) {
        const OIIO::ImageSpec& spec = specs[l];
        if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
            throw InputError(path, "", "the texture has no pixels");
        if (static_cast<long long>(spec.width) * spec.height > kMaxTexels)
            throw InputError(path, "",
                             "the texture is " + std::to_string(spec.width) + "x" +
                                 std::to_string(spec.height) + ", more than the " +
                                 std::to_string(kMaxTexels) + " texels clshade reads");
        std::vector<float> data(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
        if (!in->read_image(0, static_cast<int>(l), 0, spec.nchannels, TypeDesc::FLOAT,
                            data.data()))
            throw InputError(path, "", "cannot decode the texture: " + in->geterror());
        t.levels.push_back(decode(path, spec, data, kind, t.srgb));
    }
    t.levels_from_file = chain;
    while (t.levels.back().width > 1 || t.levels.back().height > 1)
        t.levels.push_back(next_mip_level(t.levels.back()));
    return t;
}

void load_scene_textures(Scene& scene, bool strict, AssetCache* cache) {
    std::map<std::pair<std::string, int>, int> loaded;  // (path, kind) -> index
    auto warn = [&](const std::string& w) {
        for (const std::string& old : scene.warnings)
            if (old == w) return;
        scene.warnings.push_back(w);
    };
    for (Material& m : scene.materials) {
        if (strict && !m.texture_problems.empty()) {
            const Material::Problem& p = m.texture_problems.front();
            throw InputError(p.file, p.place, p.what + " (--strict)");
        }
        const std::pair<TextureMap*, TextureKind> maps[] = {
            {&m.map_Ka, TextureKind::Colour},  {&m.map_Kd, TextureKind::Colour},
            {&m.map_Ks, TextureKind::Colour},  {&m.map_Ns, TextureKind::Scalar},
            {&m.map_d, TextureKind::Alpha},    {&m.map_bump, TextureKind::Scalar},
            {&m.map_norm, TextureKind::Normal}};
        for (const auto& [map, kind] : maps) {
            map->texture = -1;
            if (map->path.empty()) continue;
            const std::string place = "line " + std::to_string(map->line);
            std::error_code ec;
            if (!std::filesystem::is_regular_file(map->path, ec) &&
                map->path.find('\\') != std::string::npos) {
                // Windows exporters write `map_Kd .\wood.jpg` (assimp's spider.mtl): where no
                // file has the name as written, a backslash is a folder separator.
                std::string slashed = map->path;
                std::replace(slashed.begin(), slashed.end(), '\\', '/');
                slashed = std::filesystem::path(slashed).lexically_normal().string();
                if (std::filesystem::is_regular_file(slashed, ec)) map->path = slashed;
            }
            if (!std::filesystem::is_regular_file(map->path, ec)) {
                const std::string what = "texture file " + map->path + " not found; map ignored";
                if (strict) throw InputError(map->mtl, place, what + " (--strict)");
                warn(map->mtl + ": " + place + ": " + what);
                continue;
            }
            const auto key = std::make_pair(map->path, static_cast<int>(kind));
            auto it = loaded.find(key);
            if (it == loaded.end()) {
                std::shared_ptr<const Texture> t;
                try {
                    t = cache ? cache->texture(map->path, kind)
                              : std::make_shared<const Texture>(load_texture(map->path, kind));
                } catch (const InputError& e) {
                    throw InputError(map->mtl, place, e.what());
                }
                it = loaded.emplace(key, static_cast<int>(scene.textures.size())).first;
                scene.textures.push_back(std::move(t));
            }
            map->texture = it->second;
        }
    }
}

}  // namespace clshade
