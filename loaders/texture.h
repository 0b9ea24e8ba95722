// clshade — texture images for the MTL maps (SPEC §3.6), decoded once with their MIP pyramid.
//
// A Texture is shared data: the kernels upload its levels as they are (host/gpu/device_scene.cpp)
// and the reference samples the same levels with its own lookup (reference/texture.cpp), so both
// filter one pyramid. docs/textures.md defines the pyramid and the lookup.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace clshade {

// How a file's texels become values: colour maps (map_Ka, map_Kd, map_Ks) are RGB and sRGB-
// decoded when the file holds integers (8 or 16 bit); scalar maps (map_Ns, bump) take the first
// channel, the alpha map (map_d) the alpha channel where the file has one (else the first), and
// normal maps (norm) RGB, all linear.
enum class TextureKind : int { Colour = 0, Scalar = 1, Alpha = 2, Normal = 3 };

const char* texture_kind_name(TextureKind kind);

// One level of the pyramid: 4 floats a texel (RGBA; scalar kinds repeat their value in RGB and
// hold 1 in A), row 0 at the top of the image (SPEC §3.6: v = 1 is row 0's top edge).
struct TextureLevel {
    int width = 0, height = 0;
    std::vector<float> rgba;
};

struct Texture {
    std::string path;
    TextureKind kind = TextureKind::Colour;
    bool srgb = false;                 // the file's integers were sRGB-decoded
    bool levels_from_file = false;     // the file carried its own MIP levels (maketx output)
    std::vector<TextureLevel> levels;  // levels[0] the full image, down to 1×1
    size_t bytes() const;
};

// The next level of the box-filtered pyramid: each side halves, rounded down (at least 1), and
// every texel of the result is the exact area average of the part of `from` it covers: an even
// side averages texel pairs (2i, 2i+1); an odd side n = 2m+1 gives texel i the weights
// ((m−i)/n, m/n, (i+1)/n) over texels 2i, 2i+1, 2i+2 (so each source texel counts once).
TextureLevel next_mip_level(const TextureLevel& from);

// Reads `path` through OpenImageIO (any format it reads) as `kind`, with its MIP levels when the
// file has a full chain (OIIO's maketx output), else builds them with next_mip_level. Throws
// InputError(path, "", ...) when the file cannot be read, is empty, larger than 16384² texels,
// or holds NaN/infinite or negative values.
Texture load_texture(const std::string& path, TextureKind kind);

struct Scene;
class AssetCache;

// Loads every map the scene's materials name into scene.textures (each file and kind once;
// through `cache` when given) and sets TextureMap::texture. A missing file or a map with an
// unsupported option (Material::texture_problems) is a warning naming the MTL file and line, and
// the map is ignored; with `strict` it throws that InputError instead. A file that exists but is
// not a usable image throws InputError(MTL file, "line N", ...).
void load_scene_textures(Scene& scene, bool strict, AssetCache* cache);

}  // namespace clshade
