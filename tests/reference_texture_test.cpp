// The reference's texture lookup and pixel footprint (SPEC §3.6, docs/textures.md), against
// values computed by hand: texel centres, repeat and clamp, the LOD formula and its level blend,
// anisotropic probe count and placement, and the exact footprint of a plane seen head-on.
#include <gtest/gtest.h>

#include <cmath>

#include "loaders/texture.h"
#include "reference/reference.h"
#include "reference/texture.h"

namespace clshade::reference {
namespace {

// A W × H texture whose level 0 is f(x, y) (scalar, in every channel), pyramid box-filtered.
template <class F>
Texture make_texture(int W, int H, F f) {
    Texture t;
    t.kind = TextureKind::Scalar;
    TextureLevel l;
    l.width = W;
    l.height = H;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const float v = f(x, y);
            l.rgba.insert(l.rgba.end(), {v, v, v, 1.0f});
        }
    t.levels.push_back(l);
    while (t.levels.back().width > 1 || t.levels.back().height > 1)
        t.levels.push_back(next_mip_level(t.levels.back()));
    return t;
}

// A footprint at (u, v) whose x axis spans (ax, ay) and y axis (bx, by) in uv.
Footprint at(double u, double v, glm::dvec2 dx = {0, 0}, glm::dvec2 dy = {0, 0}) {
    Footprint fp;
    fp.uv = {u, v};
    fp.duv_dx = dx;
    fp.duv_dy = dy;
    fp.bounded = true;
    return fp;
}

double sample(const Texture& t, const Footprint& fp, TextureFilter f = TextureFilter::Trilinear,
              const TextureMap& map = TextureMap{}) {
    return sample_texture(t, map, fp, f).x;
}

float texel_value(int x, int y) { return float((x * 7 + y * 3) % 11); }

TEST(ReferenceTexture, TexelCentresReturnTheTexelAndHalfwayIsTheMean) {
    const Texture t = make_texture(8, 4, texel_value);
    // Texel (i, j)'s centre: u = (i + ½)/8, v = 1 − (j + ½)/4 (row 0 at the top).
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 8; ++i)
            EXPECT_DOUBLE_EQ(sample(t, at((i + 0.5) / 8, 1 - (j + 0.5) / 4)), texel_value(i, j));
    EXPECT_DOUBLE_EQ(sample(t, at(2.0 / 8, 1 - 1.5 / 4)),
                     0.5 * (texel_value(1, 1) + texel_value(2, 1)));
}

TEST(ReferenceTexture, RepeatWrapsAndClampHoldsTheEdge) {
    const Texture t = make_texture(8, 4, texel_value);
    // u = 0 lies between texel 7 (wrapped) and texel 0.
    EXPECT_DOUBLE_EQ(sample(t, at(0.0, 1 - 0.5 / 4)),
                     0.5 * (texel_value(7, 0) + texel_value(0, 0)));
    EXPECT_DOUBLE_EQ(sample(t, at(3 + 1.5 / 8, -2 + 1 - 2.5 / 4)), texel_value(1, 2));
    TextureMap clamp;
    clamp.clamp = true;
    EXPECT_DOUBLE_EQ(sample(t, at(0.0, 1 - 0.5 / 4), TextureFilter::Trilinear, clamp),
                     texel_value(0, 0));
    EXPECT_DOUBLE_EQ(sample(t, at(5.0, -3.0), TextureFilter::Trilinear, clamp), texel_value(7, 3));
}

// -s and -o: (s, t) = scale·(u, v) + offset.
TEST(ReferenceTexture, ScaleAndOffsetMoveTheCoordinates) {
    const Texture t = make_texture(8, 4, texel_value);
    TextureMap m;
    m.scale = {2.0f, 0.5f};
    m.offset = {0.25f, 0.5f};
    const double s = (3 + 0.5) / 8, tt = 1 - (2 + 0.5) / 4;  // texel (3, 2)
    EXPECT_DOUBLE_EQ(sample(t, at((s - 0.25) / 2, (tt - 0.5) / 0.5), TextureFilter::Trilinear, m),
                     texel_value(3, 2));
}

// ρ = the footprint's largest component in level-0 texels (each axis in its own texels),
// λ = f + ρ/2^f − 1 with f = ⌊log2 ρ⌋: 2 texels is level 1, 4 level 2, 3 halfway between 1 and
// 2, 2.5 a quarter of the way; a diagonal footprint (2, 2) is level 1 (its length 2√2 is not
// what counts).
TEST(ReferenceTexture, TheLodFormulaPicksAndBlendsLevels) {
    const Texture t = make_texture(16, 16, texel_value);
    auto level_value = [&](size_t l, double u, double v) {  // bilinear at level l, by hand
        const TextureLevel& L = t.levels[l];
        const double x = u * L.width - 0.5, y = (1 - v) * L.height - 0.5;
        const int i = int(std::floor(x)), j = int(std::floor(y));
        const double fx = x - i, fy = y - j;
        auto tx = [&](int a, int b) {
            a = (a % L.width + L.width) % L.width;
            b = (b % L.height + L.height) % L.height;
            return double(L.rgba[(size_t(b) * L.width + a) * 4]);
        };
        return (1 - fy) * ((1 - fx) * tx(i, j) + fx * tx(i + 1, j)) +
               fy * ((1 - fx) * tx(i, j + 1) + fx * tx(i + 1, j + 1));
    };
    const double u = 0.3, v = 0.6;
    EXPECT_NEAR(sample(t, at(u, v, {2.0 / 16, 0}, {0, 1.0 / 16})), level_value(1, u, v), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {0, 0}, {0, -4.0 / 16})), level_value(2, u, v), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {3.0 / 16, 0})),
                0.5 * (level_value(1, u, v) + level_value(2, u, v)), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {0, 0}, {0, 2.5 / 16})),
                0.75 * level_value(1, u, v) + 0.25 * level_value(2, u, v), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {2.0 / 16, 2.0 / 16})), level_value(1, u, v), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {1.5 / 16, -1.5 / 16}, {-1.0 / 16, 3.0 / 16})),
                0.5 * (level_value(1, u, v) + level_value(2, u, v)), 1e-12);
    // Below one texel: level 0; beyond the pyramid: the 1×1 level; unbounded: the 1×1 level.
    EXPECT_NEAR(sample(t, at(u, v, {0.2 / 16, 0})), level_value(0, u, v), 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {100, 0})), t.levels.back().rgba[0], 1e-6);
    Footprint unbounded = at(u, v);
    unbounded.bounded = false;
    EXPECT_NEAR(sample(t, unbounded), t.levels.back().rgba[0], 1e-6);
}

// A non-square map measures each axis in its own texels: on a 32 × 8 map, 2 texels along s
// (2/32) and 2 along t (2/8) both read level 1 (OpenImageIO's TextureSystem scales both by
// min(width, height) = 8 and would read level 0 for the first: docs/textures.md).
TEST(ReferenceTexture, ANonSquareMapMeasuresEachAxisInItsOwnTexels) {
    const Texture t = make_texture(32, 8, texel_value);
    ASSERT_GE(t.levels.size(), 3u);
    const double u = 0.37, v = 0.58;
    const double level1 = sample(t, at(u, v, {0, 0}, {0, 2.0 / 8}));
    const double level0 = sample(t, at(u, v));
    EXPECT_GT(std::abs(level1 - level0), 1e-3);
    EXPECT_NEAR(sample(t, at(u, v, {2.0 / 32, 0})), level1, 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, {0, 0}, {-2.0 / 32, 1.0 / 8})), level1, 1e-12);
}

// Anisotropic: N = min(16, ⌈major/minor⌉) trilinear probes of footprint major/N along the major
// axis at ((k + ½)/N − ½)·axis.
TEST(ReferenceTexture, AnisotropicProbesAlongTheMajorAxis) {
    const Texture t = make_texture(64, 64, texel_value);
    const glm::dvec2 major(6.0 / 64, 3.0 / 64), minor(-0.5 / 64, 0.9 / 64);  // ratio 6.5
    const double len = std::hypot(6.0, 3.0), minor_len = std::hypot(0.5, 0.9);
    const int n = int(std::ceil(len / minor_len));
    ASSERT_EQ(n, 7);
    const double u = 0.41, v = 0.77;
    double want = 0;
    for (int k = 0; k < n; ++k) {
        const double o = (k + 0.5) / n - 0.5;
        // A trilinear probe with footprint len / n texels (an isotropic axis of that length).
        want += sample(t, at(u + o * major.x, v + o * major.y, {len / n / 64, 0}, {0, 0}));
    }
    want /= n;
    EXPECT_NEAR(sample(t, at(u, v, minor, major), TextureFilter::Anisotropic), want, 1e-12);
    EXPECT_NEAR(sample(t, at(u, v, major, minor), TextureFilter::Anisotropic), want, 1e-12);
    // The trilinear filter takes the major axis's largest component as its footprint: blurrier.
    EXPECT_GT(std::abs(sample(t, at(u, v, major, minor)) - want), 1e-3);
}

// A plane facing the camera: the footprint is exactly the pixel's size at the plane.
TEST(ReferenceTexture, TheFootprintOfAPlaneSeenHeadOnIsThePixelPitch) {
    Scene s;
    s.camera.position = {0, 0, 3};
    s.camera.look_at = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.camera.fov_y_deg = 60;
    s.camera.width = 40;
    s.camera.height = 20;
    s.positions = {{-10, -10, 0}, {10, -10, 0}, {-10, 10, 0}};
    s.texcoords = {{-10, -10}, {10, -10}, {-10, 10}};  // uv = world (x, y)
    s.materials = {Material{}};
    Triangle tri{};
    tri.vertex[0] = 0, tri.vertex[1] = 1, tri.vertex[2] = 2;
    tri.normal[0] = tri.normal[1] = tri.normal[2] = Triangle::kNoNormal;
    tri.texcoord[0] = 0, tri.texcoord[1] = 1, tri.texcoord[2] = 2;
    s.triangles = {tri};
    const double pitch = 2 * 3 * std::tan(M_PI / 6) / 20;  // world units a pixel at z = 0
    const SurfacePoint p = surface_point(s, 13, 7, 0);
    const Footprint fp = pixel_footprint(
        s, 13, 7, tri,
        {1 - (p.P.x + 10) / 20 - (p.P.y + 10) / 20, (p.P.x + 10) / 20, (p.P.y + 10) / 20});
    EXPECT_TRUE(fp.bounded);
    EXPECT_NEAR(fp.uv.x, p.P.x, 1e-12);
    EXPECT_NEAR(fp.uv.y, p.P.y, 1e-12);
    EXPECT_NEAR(p.uv.x, p.P.x, 1e-12);
    EXPECT_NEAR(fp.duv_dx.x, pitch, 1e-12);
    EXPECT_NEAR(fp.duv_dx.y, 0, 1e-12);
    EXPECT_NEAR(fp.duv_dy.x, 0, 1e-12);
    EXPECT_NEAR(fp.duv_dy.y, -pitch, 1e-12);  // image rows grow down, v up
}

// A plane seen edge-on from its own side: rays above the horizon never meet it.
TEST(ReferenceTexture, ANeighbourRayAboveTheHorizonLeavesTheFootprintUnbounded) {
    Scene s;
    s.camera.position = {0, 1, 0};
    s.camera.look_at = {0, 1, -1};
    s.camera.up = {0, 1, 0};
    s.camera.fov_y_deg = 60;
    s.camera.width = 20;
    s.camera.height = 20;
    s.positions = {{-100, 0, 10}, {100, 0, 10}, {0, 0, -1000}};
    s.texcoords = {{0, 0}, {1, 0}, {0, 1}};
    Triangle tri{};
    tri.vertex[0] = 0, tri.vertex[1] = 1, tri.vertex[2] = 2;
    tri.texcoord[0] = 0, tri.texcoord[1] = 1, tri.texcoord[2] = 2;
    // The camera looks level at height 1: rows below the middle (10) see the floor, rows above
    // look up and their rays never meet its plane.
    const Footprint below = pixel_footprint(s, 10, 12, tri, {1.0 / 3, 1.0 / 3, 1.0 / 3});
    EXPECT_TRUE(below.bounded);
    const Footprint above = pixel_footprint(s, 10, 5, tri, {1.0 / 3, 1.0 / 3, 1.0 / 3});
    EXPECT_FALSE(above.bounded);
}

}  // namespace
}  // namespace clshade::reference
