// Issue 14, item 5: an external check of the kernels' trilinear filter against OpenImageIO's own
// TextureSystem (MIP mode trilinear, bilinear within a level, no anisotropy), on the textured
// examples' map_Kd lookups. TextureSystem reads a MIP-mapped file holding exactly clshade's
// pyramid (written level by level from loaders/texture.cpp's levels), so the texels, the texel
// centres, the wrap and the level blend are compared, and then the one thing that differs: how
// each picks its MIP level from the same derivatives (docs/textures.md, "OpenImageIO's
// TextureSystem").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "loaders/scene_loader.h"
#include "loaders/texture.h"
#include "reference/reference.h"
#include "reference/texture.h"
#include "tests/loaders_test_util.h"
#include "tests/support/kernel_fixture.h"

namespace clshade {
namespace {

using testing_loaders::ScratchDir;

// Writes the pyramid `t` as a tiled, MIP-mapped float EXR (level k = t.levels[k], texel for
// texel): what TextureSystem then filters is clshade's own pyramid.
void write_pyramid(const Texture& t, const std::string& path) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->supports("mipmap"));
    for (size_t k = 0; k < t.levels.size(); ++k) {
        const TextureLevel& l = t.levels[k];
        OIIO::ImageSpec spec(l.width, l.height, 4, OIIO::TypeDesc::FLOAT);
        spec.tile_width = spec.tile_height = 64;
        spec.attribute("textureformat", "Plain Texture");
        spec.attribute("openexr:levelmode", 1);     // MIPMAP_LEVELS
        spec.attribute("openexr:roundingmode", 0);  // ROUND_DOWN: ⌊half⌋, as clshade's pyramid
        ASSERT_TRUE(out->open(
            path, spec, k == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendMIPLevel))
            << out->geterror();
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, l.rgba.data())) << out->geterror();
    }
    ASSERT_TRUE(out->close());
}

// TextureSystem's trilinear level choice, as OpenImageIO's texturesys.cpp does it
// (texture_lookup_trilinear_mipmap, compute_miplevels): filtwidth = the largest of |∂s/∂x|,
// |∂s/∂y|, |∂t/∂x|, |∂t/∂y| (conservative_filter); the first level m whose min(width, height)
// × filtwidth ≤ 1, blended with level m − 1 by 2·(that product) − 1; the finest level where m =
// 0, the coarsest where no level is that fine.
struct LevelBlend {
    int lo = 0, hi = 0;
    double blend = 0;  // weight of `hi`
};
LevelBlend texture_system_levels(const Texture& t, double filtwidth) {
    LevelBlend r;
    const int n = int(t.levels.size());
    for (int m = 0; m < n; ++m) {
        const double ras = float(filtwidth) *
                           float(std::min(t.levels[size_t(m)].width, t.levels[size_t(m)].height));
        if (ras <= 1.0) {
            if (m == 0) return r;
            r.lo = m - 1;
            r.hi = m;
            r.blend = std::clamp(2.0 * ras - 1.0, 0.0, 1.0);
            return r;
        }
    }
    r.lo = r.hi = n - 1;
    return r;
}

// The reference's own trilinear lookup (reference/texture.cpp) at the level blend `b`: a
// footprint of 2^lo · (1 + blend) level-0 texels along s (λ = lo + blend in its rule).
glm::dvec4 reference_at(const Texture& t, const TextureMap& map, const reference::Footprint& fp,
                        const LevelBlend& b) {
    reference::Footprint f = fp;
    const double rho = std::ldexp(1.0 + b.blend, b.lo);
    f.duv_dx = {rho / (t.levels[0].width * double(map.scale.x)), 0.0};
    f.duv_dy = {0.0, 0.0};
    f.bounded = true;
    return reference::sample_texture(t, map, f, TextureFilter::Trilinear);
}

struct Comparison {
    double same_lod = 0;     // kernel vs TextureSystem, derivatives that give TS the kernel's λ
    double same_derivs = 0;  // kernel vs TextureSystem, the footprint's own derivatives
    double emulated = 0;     // TextureSystem (own derivatives) vs the reference at TS's levels
    size_t lookups = 0, skipped = 0;
};

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-3); }

Comparison compare(const std::string& example, int w, int h) {
    Comparison c;
    ScratchDir dir;
    SceneLoadOptions o;
    o.width = w;
    o.height = h;
    const Scene s = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/" + example, o);
    EXPECT_EQ(s.texture_filter, TextureFilter::Trilinear);
    std::map<int, OIIO::ustring> files;
    for (const Material& m : s.materials) {
        if (!m.map_Kd.present() || files.count(m.map_Kd.texture)) continue;
        const Texture& t = *s.textures[size_t(m.map_Kd.texture)];
        const std::string path = dir.path("kd" + std::to_string(m.map_Kd.texture) + ".exr");
        write_pyramid(t, path);
        // The file holds the pyramid exactly (clshade reads a file's own levels as they are).
        const Texture back = load_texture(path, TextureKind::Colour);
        EXPECT_TRUE(back.levels_from_file);
        EXPECT_EQ(back.levels.size(), t.levels.size());
        for (size_t k = 0; k < std::min(back.levels.size(), t.levels.size()); ++k)
            EXPECT_EQ(back.levels[k].rgba, t.levels[k].rgba) << path << " level " << k;
        files[m.map_Kd.texture] = OIIO::ustring(path);
    }
    EXPECT_FALSE(files.empty());

    const VisibilityBuffer vis = rasterize(s);
    const ShadedImage k = testing::test_shader().shade(s, vis, true);

    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    OIIO::TextureOpt opt;
    opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
    opt.interpmode = OIIO::TextureOpt::InterpBilinear;
    opt.anisotropic = 1;
    for (int y = 0; y < vis.height; ++y)
        for (int x = 0; x < vis.width; ++x) {
            const size_t i = size_t(y) * vis.width + x;
            const std::uint32_t prim = vis.prim[i];
            if (prim == VisibilityBuffer::kMiss) continue;
            const Triangle& tri = s.triangles[prim];
            const Material& m = s.materials[tri.material];
            if (!tri.textured() || !m.map_Kd.present()) continue;
            const reference::SurfacePoint p = reference::surface_point(s, x, y, prim);
            // The footprint's derivatives (they do not depend on the barycentrics given; its
            // uv is set to the pixel's).
            reference::Footprint fp =
                reference::pixel_footprint(s, x, y, tri, glm::dvec3(1.0 / 3.0));
            if (!fp.bounded) continue;
            fp.uv = p.uv;
            const TextureMap& map = m.map_Kd;
            const Texture& t = *s.textures[size_t(map.texture)];
            opt.swrap = opt.twrap =
                map.clamp ? OIIO::TextureOpt::WrapClamp : OIIO::TextureOpt::WrapPeriodic;
            // TextureSystem's t runs down the image: t_TS = 1 − t.
            const double su = map.scale.x, sv = map.scale.y;
            const float s0 = float(su * p.uv.x + map.offset.x);
            const float t0 = float(1.0 - (sv * p.uv.y + map.offset.y));
            const double dsdx = su * fp.duv_dx.x, dtdx = -sv * fp.duv_dx.y;
            const double dsdy = su * fp.duv_dy.x, dtdy = -sv * fp.duv_dy.y;
            // The kernel's λ (docs/textures.md): the footprint's largest component in level-0
            // texels, ρ, through log2 made linear between powers of two.
            const double W = t.levels[0].width, H = t.levels[0].height;
            const double rho = std::max(
                {std::abs(dsdx) * W, std::abs(dsdy) * W, std::abs(dtdx) * H, std::abs(dtdy) * H});
            const double last = double(t.levels.size() - 1);
            const double lambda =
                rho > 1 ? std::min(std::floor(std::log2(rho)) +
                                       rho / std::exp2(std::floor(std::log2(rho))) - 1.0,
                                   last)
                        : 0.0;
            // The isotropic derivative for which TextureSystem's rule lands on that λ.
            const int f = int(std::floor(lambda));
            const double g = lambda - f;
            auto minwh = [&](int level) {
                return double(
                    std::min(t.levels[size_t(level)].width, t.levels[size_t(level)].height));
            };
            double width;
            if (lambda >= last)
                width = 1e6;  // the coarsest level
            else if (g == 0.0)
                width = f == 0 ? 1.0 / minwh(0) : 1.0 / minwh(f);
            else
                width = (1.0 + g) / (2.0 * minwh(f + 1));
            if (lambda < last && g > 0.0 && minwh(f) == minwh(f + 1)) {
                ++c.skipped;  // a non-square pyramid's tail, where min(w, h) stops halving
                continue;
            }
            float same_lod[3], own[3];
            EXPECT_TRUE(ts->texture(files[map.texture], opt, s0, t0, float(width), 0.0f, 0.0f,
                                    float(width), 3, same_lod))
                << ts->geterror();
            EXPECT_TRUE(ts->texture(files[map.texture], opt, s0, t0, float(dsdx), float(dtdx),
                                    float(dsdy), float(dtdy), 3, own))
                << ts->geterror();
            const double filtwidth = std::max({std::abs(float(dsdx)), std::abs(float(dsdy)),
                                               std::abs(float(dtdx)), std::abs(float(dtdy))});
            const glm::dvec4 em = reference_at(t, map, fp, texture_system_levels(t, filtwidth));
            for (int ch = 0; ch < 3; ++ch) {
                const double kernel = double(k.Kd[i * 3 + ch]) / double(m.Kd[ch]);
                c.same_lod += rel(kernel, same_lod[ch]);
                c.same_derivs += rel(kernel, own[ch]);
                c.emulated += rel(em[ch], own[ch]);
            }
            ++c.lookups;
        }
    OIIO::TextureSystem::destroy(ts);
    if (c.lookups > 0) {
        c.same_lod /= 3.0 * double(c.lookups);
        c.same_derivs /= 3.0 * double(c.lookups);
        c.emulated /= 3.0 * double(c.lookups);
    }
    std::printf(
        "%s at %dx%d: %zu map_Kd lookups (%zu skipped): kernel vs TextureSystem at the "
        "kernel's LOD %.3g, with the same derivatives %.3g; TextureSystem vs the "
        "reference at TextureSystem's LOD %.3g (mean relative differences)\n",
        example.c_str(), w, h, c.lookups, c.skipped, c.same_lod, c.same_derivs, c.emulated);
    return c;
}

// The kernels' trilinear is OpenImageIO's: at the same coordinates and the same MIP level and
// blend, over the same pyramid, the two agree to ~1e-6; and with the same derivatives (issue 14's
// check: mean ≤ 1%) too, since the kernels pick the level as TextureSystem does (the largest
// footprint component, log2 linear between powers of two) except for one thing: the texel scale
// of a non-square map (each axis in its own texels, TextureSystem min(width, height) for both),
// which only textured.json's 256 × 128 globe shows. TextureSystem's own results are reproduced
// (mean ≤ 1e-4) by the reference's lookup at the level TextureSystem's rule picks.
TEST(KernelTextureOiio, TrilinearAgreesWithOpenImageIOsTextureSystem) {
    std::vector<std::string> examples = {"textured.json", "textured_bumped.json"};
    if (std::filesystem::exists("/usr/share/assimp/models/OBJ/spider.obj"))
        examples.push_back("textured_spider.json");  // Debian's assimp-testmodels
    for (const std::string& example : examples) {
        const Comparison c = compare(example, 320, 180);
        EXPECT_GT(c.lookups, example == "textured_spider.json" ? 4000u : 15000u) << example;
        EXPECT_LT(c.skipped, c.lookups / 100) << example;
        EXPECT_LE(c.same_lod, 1e-4) << example;
        EXPECT_LE(c.same_derivs, 0.01) << example << ": issue 14 asks for ≤ 1%";
        EXPECT_LE(c.emulated, 1e-4) << example << ": TextureSystem's level rule as documented";
        RecordProperty(example + "_same_derivatives", std::to_string(c.same_derivs));
    }
}

}  // namespace
}  // namespace clshade
