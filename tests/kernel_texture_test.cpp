// Issue 14, the shading half: the kernels' texture maps (kernels/texture.cl) against the
// reference's own lookup (reference/texture.cpp) from the same pyramid, SPEC §6 at rel 1e-3, for
// both filters, every colour and scalar map and the options -s, -o and -clamp; the `uv` AOV; and
// the scenes without maps unchanged.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <tuple>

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

// --- Normal and bump maps (docs/textures.md, "Normal and bump maps") ---------------------------

// Writes a float RGB EXR of w × h texels (linear, exact: no 8-bit rounding).
template <class F>
void write_exr(const std::string& path, int w, int h, F f) {
    std::vector<float> px(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::array<float, 3> c = f(x, y);
            for (int k = 0; k < 3; ++k) px[(size_t(y) * w + x) * 3 + k] = c[k];
        }
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
}

// The plane y = 0, x and z in [−1, 1], vn +Y, seen straight down (or up, with `below`) by a
// 64 × 64 camera. Its corners (−1, 1), (1, 1), (1, −1), (−1, −1) (x, z) take the texture
// coordinates `uv` (in that order); its material's only map is `map` (an MTL line).
struct MappedPlane {
    ScratchDir dir;
    Scene scene;
    VisibilityBuffer vis;
    ShadedImage kernel;

    MappedPlane(const std::array<glm::dvec2, 4>& uv, const std::string& map, bool below = false) {
        std::string obj = "mtllib m.mtl\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\nvn 0 1 0\n";
        for (const glm::dvec2& t : uv)
            obj += "vt " + std::to_string(t.x) + " " + std::to_string(t.y) + "\n";
        obj += "usemtl m\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n";
        dir.write("m.obj", obj);
        dir.write("m.mtl", "newmtl m\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 20\n" + map + "\n");
        dir.write("s.json", std::string("{\"camera\": {\"position\": [0, ") + (below ? "-3" : "3") +
                                ", 0], \"look_at\": [0, 0, 0], \"up\": [0, 0, -1], "
                                "\"fov_y_deg\": 40, \"width\": 64, \"height\": 64},"
                                "\"meshes\": [{\"obj\": \"m.obj\"}], \"ambient\": 0.1,"
                                "\"lights\": [{\"type\": \"directional\", \"direction\": [-0.3, "
                                "-1, -0.2], \"radiance\": 1}, {\"type\": \"point\", \"position\": "
                                "[0.5, 2, 0.5], \"intensity\": 3}]}");
    }
    void render() {
        scene = load_scene(dir.path("s.json"));
        ASSERT_EQ(scene.textures.size(), 1u);
        vis = rasterize(scene);
        kernel = testing::test_shader().shade(scene, vis, true);
    }
    // The largest difference over covered pixels between `expected` and the kernel's N AOV and
    // the reference's N; and the kernel against the reference (SPEC §6). `covered` counts.
    void expect_normal(const glm::dvec3& expected, double kernel_tol = 2e-6) {
        const glm::dvec3 want = glm::normalize(expected);
        double worst_k = 0, worst_r = 0;
        size_t covered = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const size_t i = size_t(y) * 64 + x;
                if (vis.prim[i] == VisibilityBuffer::kMiss) continue;
                ++covered;
                const reference::SurfacePoint p =
                    reference::surface_point(scene, x, y, vis.prim[i]);
                for (int c = 0; c < 3; ++c) {
                    worst_k = std::max(worst_k, std::abs(double(kernel.N[i * 3 + c]) - want[c]));
                    worst_r = std::max(worst_r, std::abs(p.N[c] - want[c]));
                }
            }
        EXPECT_GT(covered, 3000u);
        EXPECT_LT(worst_k, kernel_tol)
            << "kernel N, expected " << want.x << " " << want.y << " " << want.z;
        EXPECT_LT(worst_r, 1e-9) << "reference N";
        const ValidationMetrics m = compare_images(kernel, reference::shade(scene, vis), 1e-3);
        EXPECT_TRUE(m.pass) << "max rel " << m.max_rel_err;
    }
};

// The plane's layouts: u along +x and v along −z (dP/du = +X, dP/dv = −Z), the same turned by
// 90° (u along −z, v along −x), and mirrored in u (u along −x, v along −z).
const std::array<glm::dvec2, 4> kStraight = {
    {{0.125, 0.125}, {0.875, 0.125}, {0.875, 0.875}, {0.125, 0.875}}};
const std::array<glm::dvec2, 4> kTurned = {
    {{0.125, 0.875}, {0.125, 0.125}, {0.875, 0.125}, {0.875, 0.875}}};
const std::array<glm::dvec2, 4> kMirrored = {
    {{0.875, 0.125}, {0.125, 0.125}, {0.125, 0.875}, {0.875, 0.875}}};

void write_constant_normal_map(const ScratchDir& dir, float r, float g, float b) {
    write_exr(dir.path("n.exr"), 8, 8, [&](int, int) { return std::array<float, 3>{r, g, b}; });
}

TEST(KernelNormalMap, TheFlatTexelLeavesTheNormalUnchanged) {
    MappedPlane p(kStraight, "norm n.exr");
    write_constant_normal_map(p.dir, 0.5f, 0.5f, 1.0f);
    p.render();
    p.expect_normal({0, 1, 0}, 1e-7);
}

// n = 2c − 1 = (0.5, 0, 1) in (T, B, N): N' ∝ 0.5·T + N, T = dP/du's direction; turning the UV
// layout turns the perturbation with it.
TEST(KernelNormalMap, TheTangentFollowsTheUvLayout) {
    for (const auto& [uv, tangent] :
         {std::pair{kStraight, glm::dvec3(1, 0, 0)}, std::pair{kTurned, glm::dvec3(0, 0, -1)},
          std::pair{kMirrored, glm::dvec3(-1, 0, 0)}}) {
        MappedPlane p(uv, "norm n.exr");
        write_constant_normal_map(p.dir, 0.75f, 0.5f, 1.0f);
        p.render();
        p.expect_normal(0.5 * tangent + glm::dvec3(0, 1, 0));
    }
}

// n = (0, 0.5, 1): N' ∝ 0.5·B + N with B on dP/dv's side, also for the mirrored layout (where
// B = −N×T: the handedness comes from the UV winding); -bm 2 doubles the tangent part.
TEST(KernelNormalMap, TheBitangentTakesTheLayoutsHandedness) {
    for (const auto& [uv, bitangent] :
         {std::pair{kStraight, glm::dvec3(0, 0, -1)}, std::pair{kTurned, glm::dvec3(-1, 0, 0)},
          std::pair{kMirrored, glm::dvec3(0, 0, -1)}}) {
        MappedPlane p(uv, "norm n.exr");
        write_constant_normal_map(p.dir, 0.5f, 0.75f, 1.0f);
        p.render();
        p.expect_normal(0.5 * bitangent + glm::dvec3(0, 1, 0));
    }
    MappedPlane strong(kStraight, "norm -bm 2 n.exr");
    write_constant_normal_map(strong.dir, 0.5f, 0.75f, 1.0f);
    strong.render();
    strong.expect_normal({0, 1, -1});
}

// A height map that rises linearly with s: texel i of 64 holds (i + ½)/64, so h(s, t) = s at
// every level (the box pyramid keeps a linear ramp). On the plane u = ½ + 0.375·x (world), so
// with -bm 0.5 the displacement 0.5·h rises 0.1875 per unit of x and N' ∝ (−0.1875, 1, 0); the
// turned layout (u along −z) tilts it toward −z's opposite; from below, the normal is flipped
// with the surface: the bump seen from behind is a dent.
TEST(KernelBumpMap, AConstantSlopeTiltsTheNormalAnalytically) {
    const double slope = 0.5 * 0.375;
    for (const auto& [uv, uphill, below] : {std::tuple{kStraight, glm::dvec3(1, 0, 0), false},
                                            std::tuple{kTurned, glm::dvec3(0, 0, -1), false},
                                            std::tuple{kStraight, glm::dvec3(1, 0, 0), true}}) {
        MappedPlane p(uv, "bump -clamp on -bm 0.5 h.exr", below);
        write_exr(p.dir.path("h.exr"), 64, 4, [](int x, int) {
            const float h = (x + 0.5f) / 64.0f;
            return std::array<float, 3>{h, h, h};
        });
        p.render();
        const glm::dvec3 n = glm::dvec3(0, 1, 0) - slope * uphill;
        p.expect_normal(below ? -n : n, 1e-5);
    }
}

// A flat height map changes nothing; a bump map scaled by -bm 0 neither.
TEST(KernelBumpMap, AFlatOrUnscaledHeightLeavesTheNormal) {
    for (const char* map : {"bump flat.exr", "bump -bm 0 ramp.exr"}) {
        MappedPlane p(kStraight, map);
        write_exr(p.dir.path("flat.exr"), 4, 4, [](int, int) {
            return std::array<float, 3>{0.3f, 0.3f, 0.3f};
        });
        write_exr(p.dir.path("ramp.exr"), 16, 16, [](int x, int y) {
            const float h = float((x * 5 + y * 3) % 7) / 7.0f;
            return std::array<float, 3>{h, h, h};
        });
        p.render();
        p.expect_normal({0, 1, 0}, 1e-7);
    }
}

// A scene with both maps on one material, 8-bit files, a slanted view and both filters: the
// kernel against the reference at SPEC §6's tolerance, and the normals really moved.
TEST(KernelBumpMap, NormalAndBumpMapsTogetherMatchTheReference) {
    ScratchDir dir;
    write_png(dir.path("n.png"), 32, 32, [](int x, int y, int c) {
        const double a = 0.4 * std::sin(x * 0.7), b = 0.4 * std::cos(y * 0.5);
        const double v[3] = {a, b, std::sqrt(1 - a * a - b * b)};
        return static_cast<unsigned char>(std::lround(255 * (0.5 + 0.5 * v[c])));
    });
    write_png(dir.path("h.png"), 48, 40, [](int x, int y, int) {
        return static_cast<unsigned char>(
            std::lround(128 + 100 * std::sin(x * 0.5) * std::cos(y * 0.4)));
    });
    // A floor with smooth normals, a slanted triangle, and a back-facing one without `vn`.
    const std::string geometry =
        "v -3 0 -12\nv 3 0 -12\nv 3 0 2\nv -3 0 2\nv -1 0.3 0\nv 1 0.3 0\nv 0 1.5 -0.5\n"
        "v 1.5 0 -1\nv 2.5 0 -1.5\nv 2 1.5 -1.2\n"
        "vn 0 1 0\nvn 0.2 0.9 0.1\nvn 0 0.8 0.6\nvn 0 0.4 0.9\nvn 0.2 0.35 0.9\nvn -0.1 0.45 0.88\n"
        "vt 0 0\nvt 3 0\nvt 3 7\nvt 0 7\nvt 0.1 0.2\nvt 0.9 0.1\nvt 0.4 0.95\n"
        "usemtl m\nf 1/1/1 4/4/2 3/3/3 2/2/1\nf 5/5/4 6/6/5 7/7/6\nf 8/5 10/7 9/6\n";
    dir.write("m.obj", "mtllib m.mtl\n" + geometry);
    dir.write("plain.obj", "mtllib plain.mtl\n" + geometry);
    const std::string material = "newmtl m\nKd 0.7 0.6 0.5\nKs 0.5 0.5 0.5\nNs 30\nmap_Kd h.png\n";
    dir.write("m.mtl", material + "norm -s 3 3 n.png\nbump -bm 0.02 -s 2 2 h.png\n");
    dir.write("plain.mtl", material);
    ShaderLayout layout;
    layout.fp64 = false;
    KernelShader float_only(testing::test_runtime(), layout);
    for (const char* filter : {"trilinear", "anisotropic"}) {
        for (const char* obj : {"m", "plain"})
            dir.write(std::string(obj) + ".json",
                      std::string("{\"camera\": {\"position\": [0, 1.5, 3.5], \"look_at\": "
                                  "[0, 0.3, -2], \"width\": 160, \"height\": 100},"
                                  "\"meshes\": [{\"obj\": \"") +
                          obj + ".obj\"}], \"ambient\": 0.2, \"texture_filter\": \"" + filter +
                          "\", \"lights\": [{\"type\": \"point\", \"position\": [1, 2, 1], "
                          "\"intensity\": 10}, {\"type\": \"directional\", \"direction\": "
                          "[1, -0.5, -0.3], \"radiance\": 0.6}]}");
        const Scene s = load_scene(dir.path("m.json"));
        const Scene plain = load_scene(dir.path("plain.json"));
        const VisibilityBuffer vis = rasterize(s);
        const ShadedImage k = testing::test_shader().shade(s, vis, true);
        const ValidationMetrics m = compare_images(k, reference::shade(s, vis), 1e-3);
        EXPECT_TRUE(m.pass) << filter << ": max rel " << m.max_rel_err << " at (" << m.worst_x
                            << ", " << m.worst_y << ")";
        EXPECT_LT(m.max_rel_err, 1e-4) << filter;
        // The kernel's normals are the reference's, and they moved (premise) on every face.
        double worst = 0;
        std::vector<double> moved(3, 0.0);
        for (int y = 0; y < 100; ++y)
            for (int x = 0; x < 160; ++x) {
                const size_t i = size_t(y) * 160 + x;
                if (vis.prim[i] == VisibilityBuffer::kMiss) continue;
                const reference::SurfacePoint p = reference::surface_point(s, x, y, vis.prim[i]);
                for (int c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(double(k.N[i * 3 + c]) - p.N[c]));
                const reference::SurfacePoint q =
                    reference::surface_point(plain, x, y, vis.prim[i]);
                const size_t face = vis.prim[i] < 2 ? 0 : vis.prim[i] - 1;  // the quad is 2
                moved[face] = std::max(moved[face], 1.0 - glm::dot(p.N, q.N));
                EXPECT_GT(glm::dot(p.N, q.N), 0.3) << "the flip turns both alike";
            }
        EXPECT_LT(worst, 1e-5) << filter;
        // A device without doubles runs texture.cl in float: still within SPEC §6's tolerance.
        const ValidationMetrics single =
            compare_images(float_only.shade(s, vis), reference::shade(s, vis), 1e-3);
        EXPECT_TRUE(single.pass) << filter << " in float: max rel " << single.max_rel_err;
        for (size_t f = 0; f < 3; ++f)
            EXPECT_GT(moved[f], 0.01) << filter << ", face " << f << ": premise: the maps move N";
    }
}

}  // namespace
}  // namespace clshade
