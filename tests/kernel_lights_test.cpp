// The kernels' light formulas (kernels/lights.h, kernels/brdf.h) against values computed by hand
// from SPEC §3.2; the expected numbers are written out, not re-derived with shared code.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/kernel_fixture.h"

namespace clshade {
namespace {

using testing::GPoint;
using testing::shade_points;

Light point_light(glm::vec3 pos, float I, float range = 0) {
    PointLight l;
    l.position = pos;
    l.intensity = glm::vec3(I);
    l.range = range;
    return l;
}

GPoint matte(glm::vec3 P = glm::vec3(0.0f)) {
    GPoint p;
    p.P = P;
    p.Kd = glm::vec3(0.5f);
    return p;
}

TEST(KernelPointLight, InverseSquareAtNormalIncidence) {
    Scene s;
    s.lights = {point_light({0, 2, 0}, 8)};
    // E = 8 / 2² = 2, N·vL = 1, Kd = 0.5  ->  L = 1
    auto L = shade_points({matte()}, s);
    EXPECT_NEAR(L[0].x, 1.0f, 1e-5f);
    EXPECT_NEAR(L[0].y, 1.0f, 1e-5f);
}

TEST(KernelPointLight, CosineAtFortyFiveDegrees) {
    Scene s;
    s.lights = {point_light({2, 2, 0}, 8)};
    // d² = 8 -> E = 1; N·vL = cos 45° = 0.70710678 -> L = 0.35355339
    auto L = shade_points({matte()}, s);
    EXPECT_NEAR(L[0].x, 0.35355339f, 1e-5f);
}

TEST(KernelSpecular, BlinnPhongHalfVector) {
    Scene s;
    s.lights = {point_light({2, 2, 0}, 8)};
    GPoint p = matte();
    p.Ks = glm::vec3(0.4f);
    p.Ns = 10;
    // N·H = cos 22.5°, (cos 22.5°)^10 = 0.45305764; L = 0.5·0.70710678 + 0.4·0.45305764
    auto L = shade_points({p}, s);
    EXPECT_NEAR(L[0].x, 0.53477645f, 2e-5f);
}

TEST(KernelSpecular, PhongReflectionVector) {
    Scene s;
    s.specular = SpecularModel::Phong;
    s.lights = {point_light({2, 2, 0}, 8)};
    GPoint p = matte();
    p.Ks = glm::vec3(0.4f);
    p.Ns = 10;
    // R = (−0.7071, 0.7071, 0), R·V = 0.70710678, ^10 = 1/32; L = 0.35355339 + 0.4/32
    auto L = shade_points({p}, s);
    EXPECT_NEAR(L[0].x, 0.36605339f, 2e-5f);
}

TEST(KernelSpecular, ZeroWhenLightIsBehindTheSurface) {
    Scene s;
    s.lights = {point_light({0, -2, 0}, 8)};
    GPoint p = matte();
    p.Ks = glm::vec3(1.0f);
    p.Ns = 1;
    p.base = glm::vec3(0.25f);
    auto L = shade_points({p}, s);
    EXPECT_FLOAT_EQ(L[0].x, 0.25f);  // only the base term
}

TEST(KernelSpecular, HighExponentStaysAccurate) {
    // (cos 2°)^1000 = exp(1000·ln cos 2°) = 0.54425: the polynomial pow must hold rel 1e-4.
    Scene s;
    DirectionalLight d;
    double a = 4.0 * M_PI / 180.0;  // vL at 4° from N, V = N  ->  H at 2°
    d.direction = -glm::vec3(std::sin(a), std::cos(a), 0);
    d.radiance = glm::vec3(1.0f);
    s.lights = {d};
    GPoint p;
    p.Ks = glm::vec3(1.0f);
    p.Ns = 1000;
    auto L = shade_points({p}, s);
    const double expected = std::pow(std::cos(2.0 * M_PI / 180.0), 1000.0);
    EXPECT_NEAR(L[0].x / expected, 1.0, 1e-4);
}

TEST(KernelSpecular, SignOfNoLWithinFloatRoundingIsDecidedInDouble) {
    // S jumps at N·vL = 0 (SPEC §3.2). Here float(N)·vL is exactly 0 but N = float(N) + residual
    // has N·vL = ±1e-9: the kernel must take the double's sign, as the reference does.
    // vL = +Y, V = +X: N·H = (N·vL + N·V)/|vL + V| = 1/√2, so a lit lane gets Ks·E·0.70710678.
    ASSERT_TRUE(testing::test_shader().uses_fp64()) << "PoCL's CPU device has doubles";
    Scene s;
    DirectionalLight d;
    d.direction = {0, -1, 0};
    d.radiance = glm::vec3(1.0f);
    s.lights = {d};
    GPoint p;
    p.N = {1, 0, 0};
    p.V = {1, 0, 0};
    p.Ks = glm::vec3(1.0f);
    p.Ns = 1;
    GPoint above = p, below = p;
    above.N_lo = {0, 1e-9f, 0};
    below.N = {1, 1e-12f, 0};  // float N·vL = +1e-12 > 0, but with the residual it is < 0
    below.N_lo = {0, -1e-9f, 0};
    auto L = shade_points({above, below}, s);
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
    // The same decision for a point light straight above (vL = +Y as well).
    s.lights = {point_light({0, 1, 0}, 1)};
    L = shade_points({above, below}, s);
    EXPECT_NEAR(L[0].x, 0.70710678f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
}

Light spot_light() {
    SpotLight l;
    l.position = {0, 2, 0};
    l.direction = {0, -1, 0};
    l.intensity = glm::vec3(40.0f);
    l.total_width_deg = 30;
    l.falloff_start_deg = 20;
    return l;
}

TEST(KernelSpotLight, FullIntensityOnTheAxis) {
    Scene s;
    s.lights = {spot_light()};
    // E = 40 / 4 = 10, falloff 1, N·vL = 1 -> L = 5
    auto L = shade_points({matte()}, s);
    EXPECT_NEAR(L[0].x, 5.0f, 5e-5f);
}

TEST(KernelSpotLight, DeltaToTheFourthInsideTheFalloffBand) {
    Scene s;
    s.lights = {spot_light()};
    // θ = 25°: x = 2·tan 25° = 0.93261532; δ = (cos25 − cos30)/(cos20 − cos30) = 0.54681560,
    // δ⁴ = 0.08940536; E = 40/(x² + 4)·δ⁴ = 0.73437012; L = 0.5·cos25°·E = 0.33278268
    auto L = shade_points({matte({0.93261532f, 0, 0})}, s);
    EXPECT_NEAR(L[0].x, 0.33278268f, 2e-5f);
}

TEST(KernelSpotLight, ZeroOutsideTotalWidth) {
    Scene s;
    s.lights = {spot_light()};
    // θ = 35° > 30°: x = 2·tan 35° = 1.40041507
    auto L = shade_points({matte({1.40041507f, 0, 0})}, s);
    EXPECT_EQ(L[0].x, 0.0f);
}

TEST(KernelRangeWindow, InsideAndBeyondTheRange) {
    Scene s;
    s.lights = {point_light({0, 2, 0}, 8, 4)};
    // d = 2, range 4: window = 1 − (1/2)⁴ = 0.9375; E = 2·0.9375, L = 0.5·E = 0.9375
    GPoint inside = matte();
    GPoint beyond = matte({0, -3, 0});  // d = 5 ≥ range: 0 (light above, N up)
    auto L = shade_points({inside, beyond}, s);
    EXPECT_NEAR(L[0].x, 0.9375f, 1e-5f);
    EXPECT_EQ(L[1].x, 0.0f);
}

TEST(KernelDirectionalLight, ConstantRadianceTimesCosine) {
    Scene s;
    DirectionalLight d;
    d.direction = {0, -1, -1};  // vL = (0, 1, 1)/√2
    d.radiance = {2, 4, 6};
    s.lights = {d};
    auto L = shade_points({matte({5, 0, -7})}, s);
    EXPECT_NEAR(L[0].x, 0.5f * 0.70710678f * 2, 1e-5f);
    EXPECT_NEAR(L[0].y, 0.5f * 0.70710678f * 4, 1e-5f);
    EXPECT_NEAR(L[0].z, 0.5f * 0.70710678f * 6, 2e-5f);
}

TEST(KernelIllum, UnlitPointIsItsDiffuseColour) {
    Scene s;
    s.lights = {point_light({0, 2, 0}, 8)};
    GPoint p = matte();
    p.Kd = {0.2f, 0.4f, 0.6f};
    p.base = glm::vec3(9.0f);
    p.unlit = true;
    auto L = shade_points({p}, s);
    EXPECT_FLOAT_EQ(L[0].x, 0.2f);
    EXPECT_FLOAT_EQ(L[0].y, 0.4f);
    EXPECT_FLOAT_EQ(L[0].z, 0.6f);
}

TEST(KernelLights, ContributionsAddUpAcrossTypesAndLanes) {
    // 37 points (more than one work-item's lanes, not a multiple of them), each lit by the
    // same point + directional pair: every lane must get the same sum.
    Scene s;
    DirectionalLight d;
    d.direction = {0, -1, 0};
    d.radiance = glm::vec3(1.0f);
    s.lights = {point_light({0, 2, 0}, 8), d};
    std::vector<GPoint> pts(37, matte());
    auto L = shade_points(pts, s);
    for (const glm::vec3& l : L) EXPECT_NEAR(l.x, 1.5f, 1e-5f);  // 0.5·2 + 0.5·1
}

}  // namespace
}  // namespace clshade
