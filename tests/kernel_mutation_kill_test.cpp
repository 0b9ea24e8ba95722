// Tests written because a kernel mutant survived the rest of the suite (scripts/mutate.py,
// scripts/mutants/kernels.txt, docs/testing.md): each names the mutants it kills. They pin down
// what the kernels promise beyond "within rel 1e-3 of the reference on random scenes": spec_pow's
// documented accuracy, S = 0 for a zero base even at Ns = 0, the double-precision sign decisions
// in every lane layout and for realistic rounding, the degenerate-ray fallback, and the
// G-buffer's own contract (P and N to double precision as hi + lo, zeros in the padding).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "host/gpu/device_scene.h"
#include "host/gpu/passes.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

using testing::GPoint;

// tests/support/kernel_fixture.cpp's shade_points, for a shader of any layout.
std::vector<glm::vec3> shade_with(KernelShader& sh, const std::vector<GPoint>& points,
                                  const Scene& scene) {
    return testing::shade_points(sh, points, scene);
}

Light directional(glm::vec3 direction, float radiance = 1.0f) {
    DirectionalLight d;
    d.direction = direction;
    d.radiance = glm::vec3(radiance);
    return d;
}

Light point_light(glm::vec3 position, float intensity) {
    PointLight l;
    l.position = position;
    l.intensity = glm::vec3(intensity);
    return l;
}

// The vL the host packs for a directional light, rounded to float as the kernel reads it.
glm::dvec3 packed_to_light(glm::vec3 direction) {
    const glm::dvec3 v = -glm::normalize(glm::dvec3(direction));
    return glm::dvec3(glm::vec3(v));
}

// --- spec_pow (kernels/brdf.h) -----------------------------------------------------------------

// brdf.h documents spec_pow's relative error as ≤ 4e-5 wherever x^n ≥ 1e-5. The random scenes
// only see it through rel 1e-3, so a series coefficient could be off tenfold there unnoticed.
// Phong with V = N makes S = (vR·V)^Ns = (N·vL)^Ns: x is the cosine of the light's angle. The
// x here put log2's reduced argument t = (m − 1)/(m + 1) near both ends of |t| ≤ 0.1716, where
// the series terms matter most.
// Kills: pow-log2-t5 (and guards pow-log2-t3, pow-exp2-f3, pow-log2-centre).
TEST(KernelSpecPow, HoldsItsDocumentedAccuracyAcrossTheRangeReduction) {
    const float xs[] = {0.36f, 0.42f, 0.5f, 0.6f, 0.70f, 0.72f, 0.85f, 0.95f, 0.999f};
    const float ns[] = {1, 3, 5, 10, 20, 33, 60, 200, 1000};
    for (float x : xs) {
        const double a = std::acos(double(x));
        Scene s;
        s.specular = SpecularModel::Phong;
        s.lights = {directional({-float(std::sin(a)), -float(std::cos(a)), 0.0f})};
        const double base = packed_to_light(s.lights[0].as<DirectionalLight>()->direction).y;
        std::vector<GPoint> pts;
        std::vector<double> expected;
        for (float n : ns) {
            const double want = std::pow(base, double(n));
            if (want < 1e-5) continue;  // outside the documented domain
            // N = V = +Y, Kd = 0: L = S
            GPoint p;
            p.Ks = glm::vec3(1.0f);
            p.Ns = n;
            pts.push_back(p);
            expected.push_back(want);
        }
        const auto L = testing::shade_points(pts, s);
        for (size_t i = 0; i < pts.size(); ++i)
            EXPECT_NEAR(L[i].x / expected[i], 1.0, 4e-5) << "x = " << base << ", Ns = " << pts[i].Ns
                                                         << ": " << L[i].x << " vs " << expected[i];
    }
}

// S = max(0, ·)^Ns is 0 where its base is ≤ 0, for Ns = 0 as well (brdf.h, reference/model.cpp:
// "0^0 never yields 1"); MTL allows Ns = 0. Phong's vR·V is negative with the light lit:
// N = +Y, vL = V at 60° from N: vR·V = 2·cos²60° − 1 = −0.5.
// Kills: pow-zero-mask.
TEST(KernelSpecPow, ZeroBaseGivesZeroEvenForNsZero) {
    const float s60 = 0.86602540f, c60 = 0.5f;
    Scene s;
    s.specular = SpecularModel::Phong;
    s.lights = {directional({-s60, -c60, 0.0f})};  // vL = (sin 60°, cos 60°, 0), E = 1
    GPoint p;
    p.Kd = glm::vec3(0.5f);
    p.Ks = glm::vec3(1.0f);
    p.Ns = 0;
    GPoint behind = p, facing = p;
    behind.V = {s60, c60, 0};  // vR·V = −0.5: S = 0, L = 0.5·cos 60° = 0.25
    facing.V = {0, 1, 0};      // vR·V = N·vL = 0.5 > 0: S = 0.5^0 = 1, L = 1.25
    auto L = testing::shade_points({behind, facing}, s);
    EXPECT_NEAR(L[0].x, 0.25f, 1e-5f);
    EXPECT_NEAR(L[1].x, 1.25f, 1e-5f);
}

// brdf.h: "x ≤ 0 gives 0 ...; so does a result below 2^-64", which keeps every product with S out
// of the subnormal range. 0.5^100 = 2^-100 and 0.5^65 = 2^-65 must be exactly 0, 0.5^63 = 2^-63
// not (Phong, V = N: x = N·vL = cos 60° = 0.5 exactly in float).
// Kills: pow-negligible-unmasked (and pow-negligible-threshold from below).
TEST(KernelSpecPow, ResultsBelowTwoToTheMinus64AreZero) {
    Scene s;
    s.specular = SpecularModel::Phong;
    s.lights = {directional({-0.86602540f, -0.5f, 0.0f})};
    ASSERT_EQ(packed_to_light(s.lights[0].as<DirectionalLight>()->direction).y, 0.5);
    GPoint p;
    p.Ks = glm::vec3(1.0f);
    std::vector<GPoint> pts(3, p);
    pts[0].Ns = 100;
    pts[1].Ns = 65;
    pts[2].Ns = 63;
    const auto L = testing::shade_points(pts, s);
    EXPECT_EQ(L[0].x, 0.0f);
    EXPECT_EQ(L[1].x, 0.0f);
    EXPECT_NEAR(L[2].x / std::ldexp(1.0, -63), 1.0, 4e-5);
}

// --- the double-precision sign of N·vL (kernels/shade.cl, kernels/lights/*.h) ------------------

// Realistic near-terminator points: N is a double unit vector split into float + residual as
// the resolve kernel stores it, the light a float direction packed by the host. In each, the
// float N·vL is about 6e-8 with the wrong sign whatever the order of the float operations or
// their contraction into FMAs (checked with exact rational arithmetic when these were chosen),
// while the double N·vL, the reference's, is a few 1e-9. In the two marked *, dropping vL's y
// residual from the double test flips its sign too.
struct RoundingCase {
    glm::vec3 direction, N, N_lo;
    bool lit;  // the double-precision decision
};
const RoundingCase kRoundingCases[] = {
    {{1.5636074542999268f, -0.9139367341995239f, 0.5003669857978821f},
     {0.5355557799339294f, 0.5804045796394348f, -0.613441526889801f},
     {-2.2766226237536102e-08f, 2.6913726358657186e-08f, -1.3647190932886133e-08f},
     true},
    {{-0.10474706441164017f, -0.2111925333738327f, 0.1764359027147293f},  // *
     {-0.03619449958205223f, 0.6512237191200256f, 0.7580221891403198f},
     {1.3461527448299648e-09f, 2.400057930174171e-08f, -2.937621346177366e-08f},
     true},
    {{1.5028305053710938f, 0.34425318241119385f, 1.9624346494674683f},
     {-0.7762263417243958f, -0.12913760542869568f, 0.6170868277549744f},
     {2.4765125061776416e-08f, 4.242930451425764e-09f, 2.5791454305590378e-08f},
     false},
    {{1.3337334394454956f, -1.9420453310012817f, -0.07240127772092819f},  // *
     {-0.6079323291778564f, -0.44209569692611694f, 0.6595223546028137f},
     {2.6661702179353597e-08f, -1.1669273547454395e-08f, -2.7460700380288472e-08f},
     false},
};

// Kills: sign-band-tiny (a band of 1e-9 misses these), directional-residual-ignored.
TEST(KernelSignDecision, RealisticRoundingIsDecidedInDouble) {
    for (const RoundingCase& c : kRoundingCases) {
        // The premise: N·vL in double, from the planes and the host's vL, has the recorded sign.
        const glm::dvec3 N = glm::dvec3(c.N) + glm::dvec3(c.N_lo);
        const double NoL = glm::dot(N, -glm::normalize(glm::dvec3(c.direction)));
        ASSERT_EQ(NoL > 0, c.lit) << NoL;
        ASSERT_LT(std::abs(NoL), 1e-8);
        Scene s;
        s.lights = {directional(c.direction)};
        GPoint p;  // V = N, Ks = 1, Ns = 1, Kd = 0: lit, S = N·H = (N·vL + N·V)/|vL + V| = 1/√2
        p.N = p.V = c.N;
        p.N_lo = c.N_lo;
        p.Ks = glm::vec3(1.0f);
        const auto L = testing::shade_points({p}, s);
        if (c.lit)
            EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f) << "N·vL = " << NoL;
        else
            EXPECT_EQ(L[0].x, 0.0f) << "N·vL = " << NoL;
    }
}

// The lit/unlit pair of kernel_lights_test's SignOfNoLWithinFloatRoundingIsDecidedInDouble:
// N = +X, V = +X, vL = +Y; float N·vL = 0 or +1e-12, double ±1e-9.
std::vector<GPoint> above_and_below() {
    GPoint p;
    p.N = {1, 0, 0};
    p.V = {1, 0, 0};
    p.Ks = glm::vec3(1.0f);
    p.Ns = 1;
    GPoint above = p, below = p;
    above.N_lo = {0, 1e-9f, 0};
    below.N = {1, 1e-12f, 0};
    below.N_lo = {0, -1e-9f, 0};
    return {above, below};
}

// The correction pass runs when any light of the pixel was near its terminator, not only the
// last one visited (point lights are visited before directional ones, each type in blocks of
// CLS_NEAR_BLOCK = 32 records). The lights after the near one, a point light in its block and a
// directional light, are far from their terminators (N·vL = −1) and add nothing. Every lane of
// the work-item holds a real point: a padding lane (N = 0, so N·vL = 0 for every light) would
// trigger the pass on its own.
// Kills: near-any-overwritten, correction-disabled.
TEST(KernelSignDecision, AnEarlierLightsNearnessIsNotForgotten) {
    ASSERT_TRUE(testing::test_shader().uses_fp64());
    ASSERT_EQ(testing::test_shader().lanes(), 16);
    Scene s;
    s.lights = {point_light({0, 1, 0}, 1), point_light({-1, 0, 0}, 1), directional({1, 0, 0})};
    std::vector<GPoint> pts = above_and_below();
    pts.resize(16, pts[0]);  // the whole first work-item
    const auto L = testing::shade_points(pts, s);
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
    for (size_t i = 2; i < pts.size(); ++i) EXPECT_EQ(L[i].x, L[0].x) << "lane " << i;
}

// 16 points of one work-item and `count` point lights: the `near` ones at (0, 1, 0) (N·vL = 0 in
// float, ±1e-9 in double: above_and_below's pair), every other one at (−1, 0, 0) (N·vL = −1: it
// adds nothing). Lane 0 is lit in double by each near light (E = 1, S = 1/√2), lane 1 by none.
std::vector<glm::vec3> shade_near_lights(size_t count, const std::vector<size_t>& near) {
    Scene s;
    s.lights.assign(count, point_light({-1, 0, 0}, 1));
    for (size_t i : near) s.lights[i] = point_light({0, 1, 0}, 1);
    std::vector<GPoint> pts = above_and_below();
    pts.resize(16, pts[0]);
    return testing::shade_points(pts, s);
}

// The second pass visits the blocks the main loop noted: all of a block, not only its first
// light (here the near light is the 38th record, the 6th of the second block).
// Kills: near-block-first-only.
TEST(KernelSignDecision, ANearLightInsideItsBlockIsCorrected) {
    ASSERT_TRUE(testing::test_shader().uses_fp64());
    const auto L = shade_near_lights(64, {37});
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
}

// Past CLS_NEAR_MAX = 8 noted blocks the second pass visits every light again: ten blocks of 32
// with a near light each (the last one in the tenth), so lane 0 takes ten lights' S.
// Kills: near-overflow-ignored.
TEST(KernelSignDecision, MoreNearBlocksThanNotedTakeTheFullPass) {
    ASSERT_TRUE(testing::test_shader().uses_fp64());
    std::vector<size_t> near;
    for (size_t b = 0; b < 10; ++b) near.push_back(b * 32 + (b * 7) % 32);
    const auto L = shade_near_lights(320, near);
    EXPECT_NEAR(L[0].x, 10 * 0.70710678f, 1e-4f);
    // Lane 1 is lit in float: ten S added in the main loop, ten taken away again (to rounding).
    EXPECT_NEAR(L[1].x, 0.0f, 1e-5f);
    for (size_t i = 2; i < L.size(); ++i) EXPECT_EQ(L[i].x, L[0].x) << "lane " << i;
}

// The GPU layout (one lane a work-item, kernels/simd.h's CLS_W == 1 branch) makes the same
// double-precision decisions. kernel_vs_reference_test runs that layout on random scenes, which
// almost never put a pixel within float rounding of a terminator.
// Kills: any-scalar-never.
TEST(KernelSignDecision, OneLaneLayoutDecidesInDoubleToo) {
    ShaderLayout layout;
    layout.lanes = 1;
    layout.local = 64;
    KernelShader shader(testing::test_runtime(), layout);
    ASSERT_TRUE(shader.uses_fp64());
    Scene s;
    s.lights = {directional({0, -1, 0})};
    auto L = shade_with(shader, above_and_below(), s);
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
    s.lights = {point_light({0, 1, 0}, 1)};
    L = shade_with(shader, above_and_below(), s);
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
}

// --- resolve (kernels/resolve.cl) ---------------------------------------------------------------

// A visibility buffer can name a triangle whose plane the pixel's exact ray does not meet in
// front of the eye (the rasterizer's snapping at grazing angles; docs/design.md, "Surface
// point"): P is then the triangle's centroid, in the kernel as in the reference. Here the
// triangle lies behind the camera, so every pixel takes the fallback.
// Kills: degenerate-fallback-vertex, frame-fallback-removed.
TEST(KernelResolve, RayThatMissesThePlaneTakesTheCentroid) {
    Scene s;
    meshes::ensure_default_material(s);
    s.positions = {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}};
    s.normals = {glm::normalize(glm::vec3(0, 0, 1)), glm::normalize(glm::vec3(1, 0, 1)),
                 glm::normalize(glm::vec3(0, 1, 1))};
    s.triangles = {Triangle{{0, 1, 2}, {0, 1, 2}, 0}};
    s.camera.position = {0, 0, 0};
    s.camera.look_at = {0, 0, -1};
    s.camera.up = {0, 1, 0};
    s.camera.width = 4;
    s.camera.height = 3;
    s.lights = {point_light({0.3f, 0.4f, 3.0f}, 5)};
    meshes::update_bounds(s);
    VisibilityBuffer vis;
    vis.width = 4;
    vis.height = 3;
    vis.prim.assign(12, 0);
    // Both frame paths: the frame kernel (fused) and the G-buffer path's resolve kernels.
    ShaderLayout gbuffer_layout;
    gbuffer_layout.fused = false;
    KernelShader gbuffer(testing::test_runtime(), gbuffer_layout);
    for (KernelShader* sh : {&testing::test_shader(), &gbuffer}) {
        const ShadedImage k = sh->shade(s, vis, true);
        for (size_t p = 0; p < vis.prim.size(); ++p) {
            EXPECT_NEAR(k.P[p * 3 + 0], 1.0f / 3.0f, 1e-6f)
                << "pixel " << p << ", fused " << sh->fused();
            EXPECT_NEAR(k.P[p * 3 + 1], 1.0f / 3.0f, 1e-6f)
                << "pixel " << p << ", fused " << sh->fused();
            EXPECT_NEAR(k.P[p * 3 + 2], 2.0f, 1e-6f) << "pixel " << p << ", fused " << sh->fused();
        }
        const ValidationMetrics m = compare_images(k, reference::shade(s, vis), 1e-3);
        EXPECT_TRUE(m.pass) << "max rel " << m.max_rel_err << ", fused " << sh->fused();
    }
}

// Runs the resolve kernels alone on a rasterized sphere away from the origin (so P's float
// residuals are large), into a G-buffer first filled with NaN and longer than the points.
struct ResolvedBuffer {
    Scene scene;
    VisibilityBuffer vis;
    std::vector<cl_uint> pixels, prims;
    size_t count = 0, stride = 0;
    std::vector<float> planes;  // CLS_PLANE_COUNT × stride
    float at(int plane, size_t i) const { return planes[size_t(plane) * stride + i]; }
};

ResolvedBuffer resolve_sphere() {
    ResolvedBuffer r;
    meshes::ensure_default_material(r.scene);
    meshes::add_uv_sphere(r.scene, 400,
                          glm::translate(glm::mat4(1), {3.3f, 1.7f, -2.1f}) *
                              glm::scale(glm::mat4(1), glm::vec3(0.7f)));
    Material m;
    m.name = "shiny";
    m.Ka = {0.1f, 0.2f, 0.3f};
    m.Kd = {0.4f, 0.5f, 0.6f};
    m.Ks = {0.7f, 0.8f, 0.9f};
    m.Ns = 42;
    r.scene.materials.push_back(m);
    for (Triangle& t : r.scene.triangles) t.material = 1;
    meshes::update_bounds(r.scene);
    meshes::frame_camera(r.scene, 24, 18);
    r.vis = rasterize(r.scene);
    for (size_t p = 0; p < r.vis.prim.size(); ++p)
        if (r.vis.prim[p] != VisibilityBuffer::kMiss) {
            r.pixels.push_back(cl_uint(p));
            r.prims.push_back(r.vis.prim[p]);
        }
    r.count = r.pixels.size();
    r.stride = r.count + 37;  // padding points [count, stride)
    KernelShader& sh = testing::test_shader();
    ClRuntime& rt = sh.runtime();
    DeviceScene device(rt, r.scene);
    ResolvePass pass(sh.program(SpecularModel::BlinnPhong));
    cl::Context& ctx = rt.context();
    cl::Buffer pixels(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, r.count * sizeof(cl_uint),
                      r.pixels.data());
    cl::Buffer prims(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, r.count * sizeof(cl_uint),
                     r.prims.data());
    r.planes.assign(CLS_PLANE_COUNT * r.stride, std::numeric_limits<float>::quiet_NaN());
    cl::Buffer gbuf(ctx, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, r.planes.size() * sizeof(float),
                    r.planes.data());
    pass.run(rt, device, pack_camera(r.scene.camera, r.vis.width, r.vis.height), pixels, prims,
             r.count, gbuf, r.stride);
    rt.queue().enqueueReadBuffer(gbuf, CL_TRUE, 0, r.planes.size() * sizeof(float),
                                 r.planes.data());
    return r;
}

// P and N reach the shade kernel as float + residual, and the sign decisions read hi + lo as the
// reference's double values (docs/design.md, "Where the model jumps: decided in double"). Each
// must match the reference's surface point to ~1e-13, not just to float precision.
// Kills: residual-not-stored.
TEST(KernelResolve, GBufferHoldsPAndNToDoublePrecision) {
    const ResolvedBuffer r = resolve_sphere();
    ASSERT_GT(r.count, 50u);
    double worst_split = 0, worst_hi = 0;
    for (size_t i = 0; i < r.count; ++i) {
        const int x = int(r.pixels[i] % r.vis.width), y = int(r.pixels[i] / r.vis.width);
        const reference::SurfacePoint ref = reference::surface_point(r.scene, x, y, r.prims[i]);
        for (int c = 0; c < 3; ++c) {
            const double P = double(r.at(CLS_PLANE_PX + c, i)) + r.at(CLS_PLANE_PX_LO + c, i);
            const double N = double(r.at(CLS_PLANE_NX + c, i)) + r.at(CLS_PLANE_NX_LO + c, i);
            worst_split = std::max({worst_split, std::abs(P - ref.P[c]), std::abs(N - ref.N[c])});
            worst_hi = std::max(worst_hi, std::abs(double(r.at(CLS_PLANE_PX + c, i)) - ref.P[c]));
        }
    }
    EXPECT_LT(worst_split, 1e-11) << "hi + lo should be the double value";
    EXPECT_GT(worst_hi, 1e-8) << "premise: the float alone is off by its rounding";
}

// resolve writes every plane of the padding points [count, stride) as 0 (passes.h; shader.cpp
// relies on it: nobody else fills the band buffer, which keeps the previous band's points).
// Kills: geometry-padding-not-zeroed, material-padding-not-zeroed.
TEST(KernelResolve, PaddingPointsAreZeroInEveryPlane) {
    const ResolvedBuffer r = resolve_sphere();
    for (int plane = 0; plane < CLS_PLANE_COUNT; ++plane)
        for (size_t i = r.count; i < r.stride; ++i)
            ASSERT_EQ(r.at(plane, i), 0.0f) << "plane " << plane << ", point " << i;
    // and the real points are all written (no NaN left from the fill)
    for (int plane = 0; plane < CLS_PLANE_COUNT; ++plane)
        for (size_t i = 0; i < r.count; ++i)
            ASSERT_FALSE(std::isnan(r.at(plane, i))) << "plane " << plane << ", point " << i;
}

}  // namespace
}  // namespace clshade
