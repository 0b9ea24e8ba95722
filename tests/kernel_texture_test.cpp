// Issue 14, the shading half: the kernels' texture maps (kernels/texture.cl) against the
// reference's own lookup (reference/texture.cpp) from the same pyramid, SPEC §6 at rel 1e-3, for
// both filters, every colour and scalar map and the options -s, -o and -clamp; the `uv` AOV; and
// the scenes without maps unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include <OpenImageIO/imageio.h>

#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/loaders_test_util.h"
#include "tests/support/kernel_fixture.h"

namespace clshade {
namespace {

using testing_loaders::ScratchDir;

Scene example(const std::string& name, int w, int h) {
    SceneLoadOptions o;
    o.width = w;
    o.height = h;
    return load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/" + name, o);
}

ValidationMetrics validate(const Scene& s) {
    const VisibilityBuffer vis = rasterize(s);
    return compare_images(testing::test_shader().shade(s, vis), reference::shade(s, vis), 1e-3);
}

TEST(KernelTexture, TheTexturedExamplesMatchTheReference) {
    for (const char* name : {"textured.json", "textured_anisotropic.json"}) {
        const Scene s = example(name, 240, 135);
        ASSERT_FALSE(s.textures.empty());
        const ValidationMetrics m = validate(s);
        EXPECT_TRUE(m.pass) << name << ": max rel " << m.max_rel_err << " at (" << m.worst_x << ", "
                            << m.worst_y << ")";
        EXPECT_LT(m.max_rel_err, 1e-4) << name;
        EXPECT_GT(m.covered, 20000u);
    }
}

// Writes an 8-bit RGB PNG of w × h texels.
template <class F>
void write_png(const std::string& path, int w, int h, F f) {
    std::vector<unsigned char> px(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) px[(size_t(y) * w + x) * 3 + c] = f(x, y, c);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    out->close();
}

// Every colour and scalar map, with -s, -o and -clamp, on illum 0, 1 and 2, a quad seen at a
// slant (so the footprint is anisotropic and changes over the image), both filters.
TEST(KernelTexture, EveryMapAndOptionMatchesTheReference) {
    ScratchDir dir;
    write_png(dir.path("a.png"), 37, 23, [](int x, int y, int c) {
        return static_cast<unsigned char>((x * 29 + y * 53 + c * 71) % 256);
    });
    write_png(dir.path("b.png"), 16, 64, [](int x, int y, int c) {
        return static_cast<unsigned char>(((x / 4 + y / 8) % 2) ? 230 - 30 * c : 20 + 10 * c);
    });
    dir.write("m.mtl",
              "newmtl all\nKa 0.5 0.4 0.3\nKd 0.9 0.8 0.7\nKs 0.6 0.6 0.6\nNs 30\n"
              "map_Ka -s 3 2 a.png\nmap_Kd -o 0.3 0.1 -s 4 4 b.png\nmap_Ks -clamp on -s 1.7 1.3 "
              "-o -0.2 -0.1 a.png\nmap_Ns b.png\n"
              "newmtl unlit\nKd 1 1 1\nillum 0\nmap_Kd -clamp on b.png\n"
              "newmtl nospec\nKd 0.7 0.7 0.7\nKs 1 1 1\nillum 1\nmap_Ks a.png\nmap_Kd a.png\n");
    dir.write("m.obj",
              "mtllib m.mtl\n"
              "v -3 0 -20\nv 3 0 -20\nv 3 0 2\nv -3 0 2\n"
              "v -1 0.2 0\nv 0 0.2 0\nv 0 1.2 0\nv -1 1.2 0\n"
              "v 0.2 0.2 0\nv 1.2 0.2 0\nv 1.2 1.2 0\nv 0.2 1.2 0\n"
              "vt 0 0\nvt 3 0\nvt 3 11\nvt 0 11\n"
              "vt -0.5 -0.5\nvt 1.5 -0.5\nvt 1.5 1.5\nvt -0.5 1.5\n"
              "usemtl all\nf 1/1 4/4 3/3 2/2\n"
              "usemtl unlit\nf 5/5 6/6 7/7 8/8\n"
              "usemtl nospec\nf 9/5 10/6 11/7 12/8\n");
    for (const char* filter : {"trilinear", "anisotropic"}) {
        dir.write("s.json", std::string("{\"camera\": {\"position\": [0, 1.2, 3], \"look_at\": [0, "
                                        "0.3, -2], \"width\": 200, \"height\": 120},"
                                        "\"meshes\": [{\"obj\": \"m.obj\"}], \"ambient\": 0.3,"
                                        "\"texture_filter\": \"") +
                                filter +
                                "\", \"lights\": [{\"type\": \"point\", \"position\": [1, 3, 1], "
                                "\"intensity\": 20}]}");
        const Scene s = load_scene(dir.path("s.json"));
        ASSERT_EQ(s.textures.size(), 3u);  // a (colour), b (colour), b (scalar)
        const ValidationMetrics m = validate(s);
        EXPECT_TRUE(m.pass) << filter << ": max rel " << m.max_rel_err << " at (" << m.worst_x
                            << ", " << m.worst_y << ")";
        EXPECT_LT(m.max_rel_err, 1e-4) << filter;
    }
}

// The `uv` AOV holds the reference's texture coordinates; Kd holds the textured Kd.
TEST(KernelTexture, TheUvAndKdAovsAreTheReferences) {
    const Scene s = example("textured.json", 160, 90);
    const VisibilityBuffer vis = rasterize(s);
    const ShadedImage k = testing::test_shader().shade(s, vis, true);
    ASSERT_EQ(k.uv.size(), size_t(160) * 90 * 2);
    double worst_uv = 0, worst_kd = 0, kd_min = 1e9, kd_max = 0;
    size_t textured = 0;
    for (int y = 0; y < 90; ++y)
        for (int x = 0; x < 160; ++x) {
            const size_t i = size_t(y) * 160 + x;
            if (vis.prim[i] == VisibilityBuffer::kMiss) {
                EXPECT_EQ(k.uv[i * 2], 0.0f);
                continue;
            }
            const reference::SurfacePoint p = reference::surface_point(s, x, y, vis.prim[i]);
            ASSERT_TRUE(s.triangles[vis.prim[i]].textured());
            ++textured;
            for (int c = 0; c < 2; ++c)
                worst_uv = std::max(worst_uv, std::abs(k.uv[i * 2 + c] - p.uv[c]) /
                                                  std::max(1.0, std::abs(p.uv[c])));
            for (int c = 0; c < 3; ++c) {
                worst_kd = std::max(worst_kd, std::abs(k.Kd[i * 3 + c] - p.Kd[c]));
                kd_min = std::min(kd_min, p.Kd[c]);
                kd_max = std::max(kd_max, p.Kd[c]);
            }
        }
    EXPECT_GT(textured, 5000u);
    EXPECT_LT(worst_uv, 1e-6);
    EXPECT_LT(worst_kd, 1e-5);
    EXPECT_GT(kd_max - kd_min, 0.5) << "premise: the maps vary Kd";
}

// Anisotropic filtering keeps the checkerboard's contrast further toward the horizon: over the
// floor's far rows, the spread of Kd is larger than trilinear's.
TEST(KernelTexture, AnisotropicKeepsContrastWhereTrilinearBlurs) {
    auto spread = [](const char* name) {
        const Scene s = example(name, 320, 180);
        const VisibilityBuffer vis = rasterize(s);
        const ShadedImage k = testing::test_shader().shade(s, vis, true);
        // Rows just below the horizon (y ≈ 0.34 of the height): the floor at a grazing angle.
        double lo = 1e9, hi = 0;
        for (int y = 64; y < 72; ++y)
            for (int x = 0; x < 56; ++x) {
                const size_t i = size_t(y) * 320 + x;
                if (vis.prim[i] == VisibilityBuffer::kMiss) continue;
                lo = std::min(lo, double(k.Kd[i * 3]));
                hi = std::max(hi, double(k.Kd[i * 3]));
            }
        return hi - lo;
    };
    const double tri = spread("textured.json"), aniso = spread("textured_anisotropic.json");
    EXPECT_GT(aniso, 1.3 * tri) << "trilinear " << tri << ", anisotropic " << aniso;
}

}  // namespace
}  // namespace clshade
