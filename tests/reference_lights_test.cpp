// Tests for reference::radiance (SPEC §3.2): every light formula against values computed by hand
// and written out here (never re-derived with the reference's own code), plus pbrt-style physics
// checks (cosine weighting, inverse square, hemisphere integral).
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "common/math.h"
#include "reference/reference.h"

namespace clshade::reference {
namespace {

// A surface point at the origin facing +Y, seen from +Y; diffuse white unless a test says so.
SurfacePoint up_facing_point() {
    SurfacePoint s;
    s.P = {0, 0, 0};
    s.N = {0, 1, 0};
    s.V = {0, 1, 0};
    s.Ka = glm::dvec3(0.0);
    s.Kd = glm::dvec3(1.0);
    s.Ks = glm::dvec3(0.0);
    s.Ke = glm::dvec3(0.0);
    s.Ns = 1.0;
    s.illum = 2;
    return s;
}

Light point_light(glm::vec3 position, glm::vec3 intensity, float range = 0.0f) {
    PointLight l;
    l.position = position;
    l.intensity = intensity;
    l.range = range;
    return l;
}

Light spot_light(glm::vec3 position, glm::vec3 direction, glm::vec3 intensity,
                 float total_width_deg, float falloff_start_deg, float range = 0.0f) {
    SpotLight l;
    l.position = position;
    l.direction = direction;
    l.intensity = intensity;
    l.total_width_deg = total_width_deg;
    l.falloff_start_deg = falloff_start_deg;
    l.range = range;
    return l;
}

Light directional_light(glm::vec3 direction, glm::vec3 radiance_) {
    DirectionalLight l;
    l.direction = direction;
    l.radiance = radiance_;
    return l;
}

Scene scene_with(std::initializer_list<Light> lights,
                 SpecularModel model = SpecularModel::BlinnPhong) {
    Scene scene;
    scene.lights = lights;
    scene.specular = model;
    scene.ambient = glm::vec3(0.0f);
    return scene;
}

void expect_rgb_near(const glm::dvec3& got, const glm::dvec3& want, double tol) {
    EXPECT_NEAR(got.r, want.r, tol);
    EXPECT_NEAR(got.g, want.g, tol);
    EXPECT_NEAR(got.b, want.b, tol);
}

// --- point ------------------------------------------------------------------------------------

TEST(PointLight, InverseSquareAtKnownDistanceAndAngle) {
    // Light at (3,4,0): d = 5, vL = (0.6, 0.8, 0), N·vL = 0.8, E = I/25 = (2, 1, 4).
    // L = E * Kd * 0.8 with Kd = 0.5  ->  (0.8, 0.4, 1.6).
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    const Scene scene = scene_with({point_light({3, 4, 0}, {50, 25, 100})});
    expect_rgb_near(radiance(s, scene), {0.8, 0.4, 1.6}, 1e-12);
}

TEST(PointLight, DoublingDistanceQuartersContribution) {
    // Same direction, d = 10: E = I/100 = (0.5, 0.25, 1); L = E * 0.5 * 0.8 = (0.2, 0.1, 0.4).
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    const Scene scene = scene_with({point_light({6, 8, 0}, {50, 25, 100})});
    expect_rgb_near(radiance(s, scene), {0.2, 0.1, 0.4}, 1e-12);
}

TEST(PointLight, BelowHorizonContributesNothing) {
    const SurfacePoint s = up_facing_point();
    const Scene scene = scene_with({point_light({3, -4, 0}, {50, 50, 50})});
    expect_rgb_near(radiance(s, scene), {0, 0, 0}, 0.0);
}

// --- spot (pbrt-v3 SpotLight::Falloff) --------------------------------------------------------
// All spot tests: light 1 unit above P (d = 1, vL = +Y, N·vL = 1), I = 81, Kd = 1, so L =
// 81·falloff. The spot's direction D is tilted so that cosθ = (−vL)·D = −D.y takes the value each
// test needs.

TEST(SpotLight, FalloffIsOneOnAxis) {
    const SurfacePoint s = up_facing_point();
    const Scene scene = scene_with({spot_light({0, 1, 0}, {0, -1, 0}, glm::vec3(81), 30, 20)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(81.0), 1e-12);
}

TEST(SpotLight, FalloffIsDeltaToTheFourthInsideTheBand) {
    // cosθ = 0.9 (D = (√0.19, −0.9, 0)); total_width = acos(0.8) = 36.8698976°, falloff_start =
    // acos(0.95) = 18.1948723°. δ = (0.9 − 0.8)/(0.95 − 0.8) = 2/3, δ⁴ = 16/81, L = 81·16/81 = 16.
    // (Tolerance covers the float rounding of the angles and of D: about 1e-6 relative.)
    const SurfacePoint s = up_facing_point();
    const Scene scene = scene_with(
        {spot_light({0, 1, 0}, {0.43588989f, -0.9f, 0}, glm::vec3(81), 36.8698976f, 18.1948723f)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(16.0), 5e-5);
}

TEST(SpotLight, FalloffNearTotalWidthIsSmallButPositive) {
    // total_width 60° (cosT = 0.5), falloff_start 45° (cosF = √2/2). cosθ = 0.6:
    // δ = 0.1/(√2/2 − 0.5) = 0.2(√2 + 1) = 0.48284271, δ⁴ = 0.0016(17 + 12√2) = 0.05435290,
    // L = 81 · 0.05435290 = 4.4025850.
    const SurfacePoint s = up_facing_point();
    const Scene scene =
        scene_with({spot_light({0, 1, 0}, {0.8f, -0.6f, 0}, glm::vec3(81), 60, 45)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(4.4025850), 1e-5);
}

TEST(SpotLight, FalloffIsZeroExactlyAtTotalWidth) {
    // cosθ = cos 60° = 0.5 = cosT: δ = 0, so falloff = 0 on either side of the comparison.
    const SurfacePoint s = up_facing_point();
    const Scene scene =
        scene_with({spot_light({0, 1, 0}, {0.8660254f, -0.5f, 0}, glm::vec3(81), 60, 45)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 1e-9);
}

TEST(SpotLight, FalloffIsZeroOutsideTotalWidth) {
    // cosθ = 0.7 < cosT = 0.8.
    const SurfacePoint s = up_facing_point();
    const Scene scene = scene_with(
        {spot_light({0, 1, 0}, {0.71414284f, -0.7f, 0}, glm::vec3(81), 36.8698976f, 18.1948723f)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 0.0);
}

TEST(SpotLight, HardEdgeWhenFalloffStartEqualsTotalWidth) {
    // total_width = falloff_start = 30° (cos = 0.8660254): cosθ = 0.9 -> 1, cosθ = 0.8 -> 0.
    const SurfacePoint s = up_facing_point();
    const Scene inside =
        scene_with({spot_light({0, 1, 0}, {0.43588989f, -0.9f, 0}, glm::vec3(81), 30, 30)});
    const Scene outside =
        scene_with({spot_light({0, 1, 0}, {0.6f, -0.8f, 0}, glm::vec3(81), 30, 30)});
    expect_rgb_near(radiance(s, inside), glm::dvec3(81.0), 1e-12);
    expect_rgb_near(radiance(s, outside), glm::dvec3(0.0), 0.0);
}

TEST(SpotLight, InverseSquareOnAxis) {
    // d = 4 on the axis: E = 32/16 = 2, Kd = 1, N·vL = 1 -> L = 2.
    const SurfacePoint s = up_facing_point();
    const Scene scene = scene_with({spot_light({0, 4, 0}, {0, -1, 0}, glm::vec3(32), 30, 20)});
    expect_rgb_near(radiance(s, scene), glm::dvec3(2.0), 1e-12);
}

// --- range window (glTF KHR_lights_punctual) --------------------------------------------------
// Light 2 above P: d = 2, I = 4, E = 1 before the window; Kd = 1, N·vL = 1.

TEST(RangeWindow, InsideRangeIsOneMinusRatioToTheFourth) {
    // range 4: 1 − (2/4)⁴ = 1 − 0.0625 = 0.9375.
    const SurfacePoint s = up_facing_point();
    expect_rgb_near(radiance(s, scene_with({point_light({0, 2, 0}, glm::vec3(4), 4)})),
                    glm::dvec3(0.9375), 1e-12);
    expect_rgb_near(
        radiance(s, scene_with({spot_light({0, 2, 0}, {0, -1, 0}, glm::vec3(4), 30, 20, 4)})),
        glm::dvec3(0.9375), 1e-12);
}

TEST(RangeWindow, AtOrBeyondRangeIsZero) {
    const SurfacePoint s = up_facing_point();
    expect_rgb_near(radiance(s, scene_with({point_light({0, 2, 0}, glm::vec3(4), 2)})),
                    glm::dvec3(0.0), 0.0);
    expect_rgb_near(radiance(s, scene_with({point_light({0, 2, 0}, glm::vec3(4), 1.5f)})),
                    glm::dvec3(0.0), 0.0);
    expect_rgb_near(
        radiance(s, scene_with({spot_light({0, 2, 0}, {0, -1, 0}, glm::vec3(4), 30, 20, 1.5f)})),
        glm::dvec3(0.0), 0.0);
}

TEST(RangeWindow, ZeroRangeMeansNoWindow) {
    const SurfacePoint s = up_facing_point();
    expect_rgb_near(radiance(s, scene_with({point_light({0, 2, 0}, glm::vec3(4), 0)})),
                    glm::dvec3(1.0), 1e-12);
}

// --- directional ------------------------------------------------------------------------------

TEST(DirectionalLight, UsesNegatedNormalisedDirectionAndRadiance) {
    // direction (0,−1,−1): vL = (0,1,1)/√2, N·vL = 0.70710678; L = 0.5 · 2 · 0.70710678.
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    const Scene scene = scene_with({directional_light({0, -1, -1}, glm::vec3(2))});
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.70710678118654752), 1e-12);
}

TEST(DirectionalLight, DiffuseTermIsCosineWeighted) {
    // Physics: a Lambertian surface under a directional light of radiance 1 reflects Kd·cosθ,
    // and nothing once the light is below the horizon.
    const SurfacePoint s = up_facing_point();
    for (int deg = 0; deg <= 180; deg += 15) {
        const double th = deg * kPi / 180.0;
        const glm::vec3 dir(static_cast<float>(-std::sin(th)), static_cast<float>(-std::cos(th)),
                            0);
        const double want = std::max(0.0, std::cos(th));
        const glm::dvec3 L = radiance(s, scene_with({directional_light(dir, glm::vec3(1))}));
        EXPECT_NEAR(L.r, want, 1e-6) << "theta = " << deg;
    }
}

TEST(DirectionalLight, UniformSphereOfLightsIntegratesToPiTimesKd) {
    // Physics (pbrt-style integral check): directional lights on a latitude-longitude grid, each
    // carrying its solid angle Δω = (2π/W)(π/H) sinθ, approximate a uniform environment of
    // radiance 1; the irradiance Σ Δω max(0, N·ω) is π on any surface, so L = π·Kd.
    const int W = 128, H = 64;
    Scene scene;
    for (int j = 0; j < H; ++j) {
        for (int i = 0; i < W; ++i) {
            const double th = kPi * (j + 0.5) / H, ph = 2 * kPi * ((i + 0.5) / W - 0.5);
            const glm::dvec3 w(std::sin(th) * std::sin(ph), std::cos(th),
                               -std::sin(th) * std::cos(ph));
            const double dw = (2 * kPi / W) * (kPi / H) * std::sin(th);
            scene.lights.push_back(
                directional_light(glm::vec3(-w), glm::vec3(static_cast<float>(dw))));
        }
    }
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    EXPECT_NEAR(radiance(s, scene).g, 0.5 * kPi, 0.5 * kPi * 2e-3);
    s.N = glm::normalize(glm::dvec3(1, 1, 1));
    s.V = s.N;
    EXPECT_NEAR(radiance(s, scene).g, 0.5 * kPi, 0.5 * kPi * 2e-3);
}

// --- specular models --------------------------------------------------------------------------
// N = V = +Y, directional light from vL = (0.6, 0.8, 0), E = 1, Kd = 0.5, Ks = 1, Ns = 2.
//   diffuse = 0.5 · 0.8 = 0.4
//   Blinn-Phong: vH = normalize(0.6, 1.8, 0), N·vH = 1.8/√3.6, S = 3.24/3.6 = 0.9   -> L = 1.3
//   Phong: vR = 2·0.8·N − vL = (−0.6, 0.8, 0), vR·V = 0.8, S = 0.64               -> L = 1.04

SurfacePoint shiny_point() {
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    s.Ks = glm::dvec3(1.0);
    s.Ns = 2.0;
    return s;
}

TEST(Specular, BlinnPhongAtHandComputedHalfVector) {
    const Scene scene =
        scene_with({directional_light({-0.6f, -0.8f, 0}, glm::vec3(1))}, SpecularModel::BlinnPhong);
    expect_rgb_near(radiance(shiny_point(), scene), glm::dvec3(1.3), 1e-6);
}

TEST(Specular, PhongAtHandComputedReflection) {
    const Scene scene =
        scene_with({directional_light({-0.6f, -0.8f, 0}, glm::vec3(1))}, SpecularModel::Phong);
    expect_rgb_near(radiance(shiny_point(), scene), glm::dvec3(1.04), 1e-6);
}

TEST(Specular, KsScalesPerChannel) {
    // Ks = (1, 0.5, 0): Blinn-Phong L = 0.4 + Ks·0.9 = (1.3, 0.85, 0.4).
    SurfacePoint s = shiny_point();
    s.Ks = {1.0, 0.5, 0.0};
    const Scene scene = scene_with({directional_light({-0.6f, -0.8f, 0}, glm::vec3(1))});
    expect_rgb_near(radiance(s, scene), {1.3, 0.85, 0.4}, 1e-6);
}

TEST(Specular, BlinnPhongIsZeroWhenLightIsBehindSurface) {
    // vL = normalize(1, −0.1, 0) is below the horizon, yet N·normalize(vL + V) > 0: without the
    // "S = 0 whenever N·vL <= 0" rule a highlight would leak through. Ns = 0 too (0^0 trap).
    SurfacePoint s = shiny_point();
    const Scene scene = scene_with({directional_light({-1.0f, 0.1f, 0}, glm::vec3(1))});
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 0.0);
    s.Ns = 0.0;
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 0.0);
}

TEST(Specular, PhongIsZeroWhenLightIsBehindSurface) {
    // vL = (0.6, −0.8, 0), V = normalize(−1, 0.1, 0): vR = (−0.6, −0.8, 0), vR·V > 0, but N·vL < 0.
    SurfacePoint s = shiny_point();
    s.V = glm::normalize(glm::dvec3(-1, 0.1, 0));
    const Scene scene =
        scene_with({directional_light({-0.6f, 0.8f, 0}, glm::vec3(1))}, SpecularModel::Phong);
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 0.0);
}

TEST(Specular, ZeroBaseToTheZeroIsZero) {
    // Phong with vL = (0.6, 0.8, 0), V = (1, 0, 0): vR·V = −0.6 -> max(0, ·) = 0 and 0^0 must be 0.
    // With V = +Y instead, vR·V = 0.8 and 0.8^0 = 1.
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.0);
    s.Ks = glm::dvec3(1.0);
    s.Ns = 0.0;
    const Scene scene =
        scene_with({directional_light({-0.6f, -0.8f, 0}, glm::vec3(1))}, SpecularModel::Phong);
    s.V = {1, 0, 0};
    expect_rgb_near(radiance(s, scene), glm::dvec3(0.0), 0.0);
    s.V = {0, 1, 0};
    expect_rgb_near(radiance(s, scene), glm::dvec3(1.0), 1e-12);
}

// --- illum, ambient, emission -----------------------------------------------------------------
// Kd = (0.2, 0.4, 0.6), Ks = 1, Ns = 2, the light of the specular tests (N·vL = 0.8, S = 0.9).

SurfacePoint illum_point(int illum) {
    SurfacePoint s = shiny_point();
    s.Kd = {0.2, 0.4, 0.6};
    s.illum = illum;
    return s;
}

Scene illum_scene() {
    Scene scene = scene_with({directional_light({-0.6f, -0.8f, 0}, glm::vec3(1))});
    return scene;
}

TEST(Illum, ZeroIsKdWithoutLighting) {
    SurfacePoint s = illum_point(0);
    s.Ka = glm::dvec3(1.0);
    s.Ke = glm::dvec3(0.25);
    Scene scene = illum_scene();
    scene.ambient = glm::vec3(0.5f);
    expect_rgb_near(radiance(s, scene), {0.2, 0.4, 0.6}, 0.0);
}

TEST(Illum, OneTakesKsAsZero) {
    // Kd · 0.8 = (0.16, 0.32, 0.48).
    expect_rgb_near(radiance(illum_point(1), illum_scene()), {0.16, 0.32, 0.48}, 1e-6);
}

TEST(Illum, TwoIsDiffusePlusSpecular) {
    // (0.16, 0.32, 0.48) + 0.9.
    expect_rgb_near(radiance(illum_point(2), illum_scene()), {1.06, 1.22, 1.38}, 1e-6);
}

TEST(Illum, OtherValuesShadeAsTwo) {
    for (int illum : {3, 5, 7, 10, -1}) {
        SCOPED_TRACE(illum);
        expect_rgb_near(radiance(illum_point(illum), illum_scene()), {1.06, 1.22, 1.38}, 1e-6);
    }
}

TEST(Ambient, KaTimesAmbientPlusEmission) {
    // No lights: L = Ka∘Ia + Ke = (0.5,1,2)∘(0.25,0.25,0.5) + (0.125,0,0) = (0.25, 0.25, 1).
    SurfacePoint s = up_facing_point();
    s.Ka = {0.5, 1.0, 2.0};
    s.Ke = {0.125, 0.0, 0.0};
    Scene scene;
    scene.ambient = {0.25f, 0.25f, 0.5f};
    expect_rgb_near(radiance(s, scene), {0.25, 0.25, 1.0}, 1e-12);
}

TEST(Ambient, AddsToLightContributions) {
    // Ambient + Ke as above plus the point light of PointLight.InverseSquare... with Kd = 0.5.
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    s.Ka = {0.5, 1.0, 2.0};
    s.Ke = {0.125, 0.0, 0.0};
    Scene scene = scene_with({point_light({3, 4, 0}, {50, 25, 100})});
    scene.ambient = {0.25f, 0.25f, 0.5f};
    expect_rgb_near(radiance(s, scene), {1.05, 0.65, 2.6}, 1e-12);
}

TEST(Lights, ContributionsSum) {
    // The point light (0.8, 0.4, 1.6) + the directional light 0.70710678 (both with Kd = 0.5).
    SurfacePoint s = up_facing_point();
    s.Kd = glm::dvec3(0.5);
    const Scene scene = scene_with(
        {point_light({3, 4, 0}, {50, 25, 100}), directional_light({0, -1, -1}, glm::vec3(2))});
    expect_rgb_near(radiance(s, scene), {1.50710678, 1.10710678, 2.30710678}, 1e-8);
}

TEST(EnvironmentLight, WithoutALoadedMapIsAnError) {
    EnvironmentLight env;
    EXPECT_THROW(radiance(up_facing_point(), scene_with({env})), std::invalid_argument);
}

}  // namespace
}  // namespace clshade::reference
