// Issue 14, the loading half: `vt` carried from the OBJ into the triangles, the MTL maps and
// their options, texture images (sRGB decoding, the box-filtered MIP pyramid and its odd-size
// rule, levels read from a file that has them), missing files and --strict, the asset cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <OpenImageIO/imageio.h>
#include <glm/gtc/matrix_transform.hpp>

#include "loaders/asset_cache.h"
#include "loaders/obj_loader.h"
#include "loaders/scene_loader.h"
#include "loaders/texture.h"
#include "tests/loaders_test_util.h"

namespace clshade {
namespace {

using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

Scene load_obj(const std::string& path, const glm::dmat4& m = glm::dmat4(1.0)) {
    Scene s;
    load_obj_into(s, path, m);
    return s;
}

// Writes an 8-bit (or float) RGB(A) image of w × h texels; f(x, y, c) gives channel c.
template <class F>
void write_image(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, F f) {
    std::vector<float> px(size_t(w) * h * channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) px[(size_t(y) * w + x) * channels + c] = f(x, y, c);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(w, h, channels, type);
    ASSERT_TRUE(out->open(path, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
}

double srgb_decode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

TEST(ObjTexcoords, VtIsCarriedIntoTheTriangles) {
    ScratchDir dir;
    const Scene s = load_obj(dir.write("t.obj",
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                       "vt 0.25 0.5\nvt 0.75\nvt 0.5 1 7\n"
                                       "f 1/1 2/2 3/3\n"
                                       "f 2/-2 4/-1 3/-3\n"  // relative vt
                                       "f 1 2 4\n"));        // no vt: untextured
    ASSERT_EQ(s.triangles.size(), 3u);
    ASSERT_EQ(s.texcoords.size(), 3u);
    const Triangle& a = s.triangles[0];
    ASSERT_TRUE(a.textured());
    EXPECT_EQ(s.texcoords[a.texcoord[0]], glm::vec2(0.25f, 0.5f));
    EXPECT_EQ(s.texcoords[a.texcoord[1]], glm::vec2(0.75f, 0.0f));  // v defaults to 0
    EXPECT_EQ(s.texcoords[a.texcoord[2]], glm::vec2(0.5f, 1.0f));   // w dropped
    const Triangle& b = s.triangles[1];
    ASSERT_TRUE(b.textured());
    EXPECT_EQ(s.texcoords[b.texcoord[0]], glm::vec2(0.75f, 0.0f));
    EXPECT_EQ(s.texcoords[b.texcoord[1]], glm::vec2(0.5f, 1.0f));
    EXPECT_EQ(s.texcoords[b.texcoord[2]], glm::vec2(0.25f, 0.5f));
    EXPECT_FALSE(s.triangles[2].textured());
}

TEST(ObjTexcoords, AFaceMissingVtAtOneCornerIsUntextured) {
    ScratchDir dir;
    const Scene s = load_obj(dir.write("t.obj",
                                       "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
                                       "f 1/1 2/2 3\n"));
    ASSERT_EQ(s.triangles.size(), 1u);
    EXPECT_FALSE(s.triangles[0].textured());
    for (int c = 0; c < 3; ++c) EXPECT_EQ(s.triangles[0].texcoord[c], Triangle::kNoTexcoord);
}

// A mirroring transform swaps corners 1 and 2 (to keep the winding); the texture coordinates
// follow their vertices.
TEST(ObjTexcoords, MirroredMeshesKeepEachVertexsCoordinates) {
    ScratchDir dir;
    const std::string path =
        dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    const Scene s = load_obj(path, glm::scale(glm::dmat4(1.0), glm::dvec3(-1, 1, 1)));
    const Triangle& t = s.triangles[0];
    for (int c = 0; c < 3; ++c) {
        const glm::vec3 p = s.positions[t.vertex[c]];
        const glm::vec2 uv = s.texcoords[t.texcoord[c]];
        EXPECT_EQ(uv, glm::vec2(-p.x, p.y)) << "corner " << c;  // vt = the unmirrored (x, y)
    }
}

// Through the cache (parse_obj + append_obj) the same coordinates as the streaming load.
TEST(ObjTexcoords, ParsedAndStreamedLoadsAgree) {
    ScratchDir dir;
    std::string text;
    for (int i = 0; i < 300; ++i)
        text += "v " + std::to_string(i) + " " + std::to_string(i * i % 5) + " " +
                std::to_string(i % 7) + "\nvt " + std::to_string(i * 0.01) + " " +
                std::to_string(1 - i * 0.002) + "\n";
    for (int i = 1; i + 2 <= 300; i += 3)
        text += "f " + std::to_string(i) + "/" + std::to_string(i) + " " + std::to_string(i + 1) +
                "/-1 " + std::to_string(i + 2) + "/" + std::to_string(i + 2) + "\n";
    const std::string path = dir.write("many.obj", text);
    const Scene streamed = load_obj(path);
    Scene parsed;
    append_obj(parsed, parse_obj(path), glm::dmat4(1.0));
    ASSERT_EQ(streamed.texcoords.size(), parsed.texcoords.size());
    ASSERT_EQ(streamed.triangles.size(), parsed.triangles.size());
    for (size_t i = 0; i < streamed.triangles.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(streamed.texcoords[streamed.triangles[i].texcoord[c]],
                      parsed.texcoords[parsed.triangles[i].texcoord[c]]);
}

TEST(MtlMaps, OptionsAreKeptAndPathsResolvedAgainstTheMtlFolder) {
    ScratchDir dir;
    std::vector<std::string> warnings;
    const std::vector<Material> mats =
        load_mtl(dir.write("m/lib.mtl",
                           "newmtl a\n"
                           "map_Ka ka.png\n"
                           "map_Kd -s 2 3 1 -o 0.5 0.25 -clamp on tex/my diffuse.png\n"
                           "map_Ks -clamp off ks.png\n"
                           "map_Ns ns.png\nmap_d alpha.png\n"
                           "map_Bump -bm 0.3 bump.png\nnorm normal.png\n"),
                 warnings);
    ASSERT_EQ(mats.size(), 1u);
    EXPECT_TRUE(warnings.empty());
    const Material& m = mats[0];
    EXPECT_EQ(m.map_Ka.path, dir.path("m/ka.png"));
    EXPECT_EQ(m.map_Kd.path, dir.path("m/tex/my diffuse.png"));  // names may hold spaces
    EXPECT_EQ(m.map_Kd.scale, glm::vec2(2, 3));
    EXPECT_EQ(m.map_Kd.offset, glm::vec2(0.5f, 0.25f));
    EXPECT_TRUE(m.map_Kd.clamp);
    EXPECT_EQ(m.map_Kd.line, 3u);
    EXPECT_FALSE(m.map_Ks.clamp);
    EXPECT_EQ(m.map_Ks.scale, glm::vec2(1, 1));
    EXPECT_EQ(m.map_Ns.path, dir.path("m/ns.png"));
    EXPECT_EQ(m.map_d.path, dir.path("m/alpha.png"));
    EXPECT_EQ(m.map_bump.path, dir.path("m/bump.png"));
    EXPECT_FLOAT_EQ(m.map_bump.bm, 0.3f);
    EXPECT_EQ(m.map_norm.path, dir.path("m/normal.png"));
    EXPECT_TRUE(m.texture_problems.empty());
}

TEST(MtlMaps, AnUnsupportedOptionIgnoresTheMapWithAWarningNamingTheLine) {
    ScratchDir dir;
    std::vector<std::string> warnings;
    const std::string path = dir.write("lib.mtl",
                                       "newmtl a\nKd 1 1 1\nmap_Kd -blendu off kd.png\n"
                                       "map_Ks -clamp maybe ks.png\n");
    const std::vector<Material> mats = load_mtl(path, warnings);
    ASSERT_EQ(mats.size(), 1u);
    EXPECT_TRUE(mats[0].map_Kd.path.empty());
    EXPECT_TRUE(mats[0].map_Ks.path.empty());
    ASSERT_EQ(warnings.size(), 2u);
    EXPECT_NE(warnings[0].find(path + ": line 3: map_Kd: option -blendu is not supported"),
              std::string::npos)
        << warnings[0];
    EXPECT_NE(warnings[1].find("line 4"), std::string::npos) << warnings[1];
    ASSERT_EQ(mats[0].texture_problems.size(), 2u);
    EXPECT_EQ(mats[0].texture_problems[0].place, "line 3");
}

// A scene whose MTL names a missing texture and one with an unsupported option: warnings naming
// the MTL file and line, the maps ignored; with --strict, exit 2's InputError.
TEST(SceneTextures, MissingFilesWarnAndStrictMakesThemErrors) {
    ScratchDir dir;
    dir.write("lib.mtl", "newmtl a\nmap_Kd nowhere.png\n");
    const std::string obj = dir.write(
        "m.obj", "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\n");
    const Scene s = load_scene(obj);
    EXPECT_FALSE(s.materials.at(1).map_Kd.present());
    EXPECT_TRUE(s.textures.empty());
    bool warned = false;
    for (const std::string& w : s.warnings)
        warned |= w.find(dir.path("lib.mtl") + ": line 2: texture file " + dir.path("nowhere.png") +
                         " not found") != std::string::npos;
    EXPECT_TRUE(warned);
    SceneLoadOptions strict;
    strict.strict = true;
    const std::string e = input_error_of([&] { load_scene(obj, strict); });
    EXPECT_NE(e.find(dir.path("lib.mtl") + ": line 2: "), std::string::npos) << e;

    dir.write("lib.mtl", "newmtl a\nmap_Kd -mm 0 1 kd.png\n");
    const std::string e2 = input_error_of([&] { load_scene(obj, strict); });
    EXPECT_NE(e2.find("line 2: map_Kd: option -mm is not supported"), std::string::npos) << e2;
}

TEST(SceneTextures, AFileThatIsNoImageIsAnErrorNamingTheMtlLine) {
    ScratchDir dir;
    dir.write("kd.png", "not a png at all");
    dir.write("lib.mtl", "newmtl a\n\nmap_Kd kd.png\n");
    const std::string obj =
        dir.write("m.obj", "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    const std::string e = input_error_of([&] { load_scene(obj); });
    EXPECT_NE(e.find(dir.path("lib.mtl") + ": line 3: "), std::string::npos) << e;
}

// Windows exporters' `map_Kd .\tex.png` finds ./tex.png.
TEST(SceneTextures, BackslashesAreFolderSeparatorsWhereNoFileHasTheName) {
    ScratchDir dir;
    dir.write("sub/kd.png", "");
    write_image(dir.path("sub/kd.png"), 2, 2, 3, OIIO::TypeDesc::UINT8,
                [](int, int, int) { return 1.0f; });
    dir.write("lib.mtl", "newmtl a\nmap_Kd .\\sub\\kd.png\n");
    const std::string obj = dir.write(
        "m.obj", "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\n");
    const Scene s = load_scene(obj);
    EXPECT_TRUE(s.materials.at(1).map_Kd.present());
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0]->path, dir.path("sub/kd.png"));
}

// map_Ka and map_Kd naming one file share one texture; map_Ns of the same file is another kind.
TEST(SceneTextures, EachFileAndKindIsLoadedOnceAndTheCacheSharesThemAcrossScenes) {
    ScratchDir dir;
    write_image(dir.path("t.png"), 4, 4, 3, OIIO::TypeDesc::UINT8,
                [](int x, int y, int c) { return ((x + y + c) % 3) / 2.0f; });
    dir.write("lib.mtl", "newmtl a\nmap_Ka t.png\nmap_Kd t.png\nmap_Ns t.png\n");
    const std::string obj = dir.write(
        "m.obj", "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl a\nf 1/1 2/1 3/1\n");
    const Scene s = load_scene(obj);
    ASSERT_EQ(s.textures.size(), 2u);
    EXPECT_EQ(s.materials[1].map_Ka.texture, s.materials[1].map_Kd.texture);
    EXPECT_NE(s.materials[1].map_Ns.texture, s.materials[1].map_Kd.texture);
    EXPECT_EQ(s.textures[size_t(s.materials[1].map_Ns.texture)]->kind, TextureKind::Scalar);

    AssetCache cache;
    const Scene a = load_scene(obj, {}, &cache);
    const Scene b = load_scene(obj, {}, &cache);
    EXPECT_EQ(cache.stats().texture.loaded, 2u);
    EXPECT_EQ(cache.stats().texture.reused, 2u);
    EXPECT_EQ(a.textures[0], b.textures[0]);  // the same pyramid in memory
}

// SPEC §3.6: 8-bit colour maps are sRGB-decoded; scalar maps and float images are linear.
TEST(TextureImages, EightBitColourIsSrgbDecodedScalarAndFloatAreLinear) {
    ScratchDir dir;
    const float code = 100.0f / 255.0f;
    write_image(dir.path("c.png"), 1, 1, 3, OIIO::TypeDesc::UINT8,
                [&](int, int, int) { return code; });
    write_image(dir.path("f.exr"), 1, 1, 3, OIIO::TypeDesc::FLOAT,
                [&](int, int, int) { return 0.3f; });
    const Texture colour = load_texture(dir.path("c.png"), TextureKind::Colour);
    const Texture scalar = load_texture(dir.path("c.png"), TextureKind::Scalar);
    const Texture linear = load_texture(dir.path("f.exr"), TextureKind::Colour);
    EXPECT_TRUE(colour.srgb);
    EXPECT_NEAR(colour.levels[0].rgba[0], srgb_decode(100.0 / 255.0), 1e-6);
    EXPECT_NEAR(scalar.levels[0].rgba[0], 100.0 / 255.0, 1e-6);
    EXPECT_FALSE(linear.srgb);
    EXPECT_FLOAT_EQ(linear.levels[0].rgba[0], 0.3f);
}

// map_d reads the alpha channel where the image has one.
TEST(TextureImages, AlphaMapsReadTheAlphaChannel) {
    ScratchDir dir;
    write_image(dir.path("a.png"), 2, 1, 4, OIIO::TypeDesc::UINT8,
                [](int x, int, int c) { return c == 3 ? (x ? 1.0f : 0.0f) : 0.5f; });
    const Texture t = load_texture(dir.path("a.png"), TextureKind::Alpha);
    EXPECT_FLOAT_EQ(t.levels[0].rgba[0], 0.0f);
    EXPECT_FLOAT_EQ(t.levels[0].rgba[4], 1.0f);
}

// The box filter: even sides average pairs; an odd side n = 2m + 1 weights texels 2i, 2i+1, 2i+2
// by (m − i)/n, m/n, (i + 1)/n, so each source texel's total weight is the same.
TEST(TextureMip, BoxFilterAndTheOddSizeRule) {
    TextureLevel l;
    l.width = 5;
    l.height = 2;
    const float row[5] = {1, 2, 4, 8, 16};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 5; ++x)
            for (int c = 0; c < 4; ++c) l.rgba.push_back(row[x] * (y + 1));
    const TextureLevel n = next_mip_level(l);
    ASSERT_EQ(n.width, 2);
    ASSERT_EQ(n.height, 1);
    // m = 2: texel 0 = (2·1 + 2·2 + 1·4)/5, texel 1 = (1·4 + 2·8 + 2·16)/5; rows average 1.5×.
    EXPECT_FLOAT_EQ(n.rgba[0], 1.5f * (2 * 1 + 2 * 2 + 1 * 4) / 5.0f);
    EXPECT_FLOAT_EQ(n.rgba[4], 1.5f * (1 * 4 + 2 * 8 + 2 * 16) / 5.0f);
    // The mean is kept (the area average of the whole image).
    EXPECT_FLOAT_EQ((n.rgba[0] + n.rgba[4]) / 2, 1.5f * 31 / 5.0f);
}

TEST(TextureMip, ThePyramidGoesDownToOneTexel) {
    ScratchDir dir;
    write_image(dir.path("t.png"), 7, 3, 3, OIIO::TypeDesc::UINT8,
                [](int x, int y, int) { return ((x * 3 + y) % 5) / 4.0f; });
    const Texture t = load_texture(dir.path("t.png"), TextureKind::Scalar);
    ASSERT_EQ(t.levels.size(), 3u);  // 7×3, 3×1, 1×1
    EXPECT_EQ(t.levels[1].width, 3);
    EXPECT_EQ(t.levels[1].height, 1);
    EXPECT_EQ(t.levels[2].width, 1);
    double mean = 0;
    for (size_t i = 0; i < t.levels[0].rgba.size(); i += 4) mean += t.levels[0].rgba[i];
    mean /= 21;
    EXPECT_NEAR(t.levels[2].rgba[0], mean, 1e-6);
    EXPECT_FALSE(t.levels_from_file);
}

// A file with its own MIP chain (maketx's output, here with a lanczos3 filter, not a box) keeps
// its levels.
TEST(TextureMip, LevelsAreReadFromAFileThatHasThem) {
    ScratchDir dir;
    write_image(dir.path("flat.exr"), 16, 16, 3, OIIO::TypeDesc::FLOAT,
                [](int x, int y, int c) { return ((x / 2 + y / 3 + c) % 2) ? 0.9f : 0.1f; });
    const std::string path = dir.path("mip.exr");
    ASSERT_EQ(std::system(("maketx --filter lanczos3 '" + dir.path("flat.exr") + "' -o '" + path +
                           "' > /dev/null 2>&1")
                              .c_str()),
              0)
        << "maketx (Debian's openimageio-tools) is needed: run scripts/setup.sh";
    const Texture t = load_texture(path, TextureKind::Colour);
    EXPECT_TRUE(t.levels_from_file);
    ASSERT_EQ(t.levels.size(), 5u);  // 16, 8, 4, 2, 1
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    double from_box = 0;
    const TextureLevel box = next_mip_level(t.levels[0]);
    for (int level = 1; level < 5; ++level) {
        const int w = 16 >> level;
        std::vector<float> px(size_t(w) * w * 3);
        ASSERT_TRUE(in->read_image(0, level, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
        for (size_t i = 0; i < size_t(w) * w; ++i)
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(t.levels[size_t(level)].rgba[i * 4 + c], px[i * 3 + c]);
                if (level == 1)
                    from_box =
                        std::max(from_box, double(std::abs(box.rgba[i * 4 + c] - px[i * 3 + c])));
            }
    }
    EXPECT_GT(from_box, 1e-3) << "premise: maketx's lanczos3 levels are not a box filter's";
}

TEST(TextureImages, NaNAndNegativeTexelsAreErrors) {
    ScratchDir dir;
    write_image(dir.path("n.exr"), 2, 1, 3, OIIO::TypeDesc::FLOAT,
                [](int x, int, int) { return x ? NAN : 0.5f; });
    write_image(dir.path("m.exr"), 2, 1, 3, OIIO::TypeDesc::FLOAT,
                [](int x, int, int) { return x ? -1.0f : 0.5f; });
    EXPECT_NE(input_error_of([&] {
                  load_texture(dir.path("n.exr"), TextureKind::Colour);
              }).find("NaN value at texel (1, 0)"),
              std::string::npos);
    EXPECT_NE(input_error_of([&] {
                  load_texture(dir.path("m.exr"), TextureKind::Colour);
              }).find("negative"),
              std::string::npos);
}

}  // namespace
}  // namespace clshade
