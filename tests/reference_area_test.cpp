// The reference's area lights (SPEC §3.4) against physics and closed forms written out here, not
// with the reference's own code: the limits of issue 12 (a small distant light is the point light
// I = L_e·area·cos θ; edge-on gives nothing; a light filling the upper hemisphere gives π·L_e·Kd),
// the exact quadrature against closed forms (Ns = 0: the solid angle; Phong Ns = 1: a Lambert
// integral about the mirror direction), sides, and the sampled method's convergence.
#include <cmath>

#include <gtest/gtest.h>

#include "common/math.h"
#include "reference/reference.h"

namespace clshade::reference {
namespace {

SurfacePoint point_at_origin(glm::dvec3 N = {0, 1, 0}, glm::dvec3 V = {0, 1, 0}) {
    SurfacePoint s;
    s.P = {0, 0, 0};
    s.N = glm::normalize(N);
    s.V = glm::normalize(V);
    s.Ka = s.Ke = s.Ks = glm::dvec3(0.0);
    s.Kd = glm::dvec3(1.0);
    s.Ns = 1;
    return s;
}

AreaLight rectangle(glm::dvec3 c, glm::dvec3 u, glm::dvec3 v, double Le,
                    const std::string& method = "ltc") {
    AreaLight l;
    l.rectangle = true;
    for (const glm::dvec3& p : {c - u - v, c + u - v, c + u + v, c - u + v})
        l.vertices.push_back(glm::vec3(p));
    l.normal = glm::vec3(glm::normalize(glm::cross(u, v)));
    l.radiance = glm::vec3(float(Le));
    l.method = method;
    return l;
}

glm::dvec3 shade(const SurfacePoint& s, const Light& l,
                 SpecularModel m = SpecularModel::BlinnPhong) {
    Scene scene;
    scene.lights = {l};
    scene.specular = m;
    return radiance(s, scene);
}

// Solid angle of the triangle (a, b, c) seen from the origin (Van Oosterom & Strackee 1983).
double solid_angle(glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double num = std::abs(glm::dot(a, glm::cross(b, c)));
    const double den =
        la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
    return 2.0 * std::atan2(num, den);
}

TEST(AreaLight, UniformLightFillingTheUpperHemisphereGivesPiLeKd) {
    // A 2e5 × 2e5 square 1 above P, facing down: the hemisphere but for O(1e-5) at the horizon.
    const AreaLight l = rectangle({0, 1, 0}, {1e5, 0, 0}, {0, 0, 1e5}, 2.0);
    SurfacePoint s = point_at_origin();
    s.Kd = {0.5, 0.25, 1.0};
    const glm::dvec3 L = shade(s, l);
    EXPECT_NEAR(L.r, kPi * 2.0 * 0.5, 1e-4);
    EXPECT_NEAR(L.g, kPi * 2.0 * 0.25, 1e-4);
    EXPECT_NEAR(L.b, kPi * 2.0 * 1.0, 1e-4);
    // N = +x: the horizon clips the light to a quarter of the sphere, ∫ max(0, ω.x) = π/2.
    const glm::dvec3 side = shade(point_at_origin({1, 0, 0}, {1, 0, 0}), l);
    EXPECT_NEAR(side.r, kPi / 2 * 2.0, 1e-4);
}

TEST(AreaLight, SmallDistantLightIsThePointLightOfLeAreaCos) {
    // A 0.01 × 0.01 square 10 away along (0.6, 0.8, 0), tilted 40° from facing P.
    const glm::dvec3 c = glm::dvec3(0.6, 0.8, 0) * 10.0;
    const double tilt = radians(40.0);
    const glm::dvec3 to_p = -glm::normalize(c);
    const glm::dvec3 w(0, 0, 1);                                      // edge ⟂ to_p
    const glm::dvec3 t = glm::cross(w, to_p);                         // the other, ⟂ to_p
    const glm::dvec3 n = std::cos(tilt) * to_p + std::sin(tilt) * t;  // the light's normal
    const glm::dvec3 u = 0.005 * glm::normalize(glm::cross(n, w)) * -1.0, v = 0.005 * w;
    for (const char* method : {"sampled", "exact"}) {
        AreaLight l = rectangle(c, u, v, 3.0, method);
        ASSERT_GT(glm::dot(glm::dvec3(l.normal), to_p), 0.7);
        SurfacePoint s = point_at_origin({0, 1, 0}, glm::normalize(glm::dvec3(-0.5, 0.9, 0.1)));
        s.Kd = glm::dvec3(0.7);
        s.Ks = glm::dvec3(0.3);
        s.Ns = 10;
        PointLight p;
        p.position = glm::vec3(c);
        const double cos_l = glm::dot(glm::dvec3(l.normal), to_p);
        p.intensity = glm::vec3(float(3.0 * l.area() * cos_l));
        const glm::dvec3 got = shade(s, l), want = shade(s, p);
        EXPECT_NEAR(got.r / want.r, 1.0, 1e-5) << method;  // O((size/distance)²)
    }
}

TEST(AreaLight, LightSeenEdgeOnContributesNothing) {
    // P in the light's plane (y = 0), outside it: every method gives exactly 0.
    for (const char* method : {"ltc", "sampled", "exact"}) {
        AreaLight l = rectangle({0, 0, -3}, {1, 0, 0}, {0, 0, 1}, 5.0, method);
        l.two_sided = true;
        SurfacePoint s = point_at_origin({0, 0, -1}, {0, 0.3, -1});
        s.Ks = glm::dvec3(1);
        s.Ns = 20;
        EXPECT_EQ(shade(s, l), glm::dvec3(0.0)) << method;
        // and nearly edge-on: nearly nothing, continuously
        l = rectangle({0, 1e-6, -3}, {1, 0, 0}, {0, 0, 1}, 5.0, method);  // faces P
        EXPECT_LT(shade(s, l).r, 1e-5) << method;
    }
}

TEST(AreaLight, OneSidedIsDarkBehindTwoSidedMirrors) {
    AreaLight l = rectangle({0, 2, 0}, {0.5, 0, 0}, {0, 0, -0.5}, 1.0);  // n = +y: faces away
    const SurfacePoint s = point_at_origin();
    EXPECT_EQ(shade(s, l), glm::dvec3(0.0));
    l.two_sided = true;
    const AreaLight front = rectangle({0, 2, 0}, {0.5, 0, 0}, {0, 0, 0.5}, 1.0);
    EXPECT_NEAR(shade(s, l).r, shade(s, front).r, 1e-15);
    EXPECT_GT(shade(s, front).r, 0.05);
}

TEST(AreaLight, ExactQuadratureMatchesClosedForms) {
    // Blinn-Phong with Ns = 0: S = 1 wherever N·ω > 0 (N·H > 0 there), so ∫ S dω is the solid
    // angle: two triangles of the rectangle.
    const glm::dvec3 c(0.3, 1.5, -0.4), u(0.8, 0.1, 0), v(0, 0.2, 0.6);
    AreaLight l = rectangle(c, u, v, 1.0, "exact");  // u × v faces down toward P
    SurfacePoint s = point_at_origin({0, 1, 0}, {0.4, 1, 0.2});
    s.Kd = glm::dvec3(0);
    s.Ks = glm::dvec3(1);
    s.Ns = 0;
    glm::dvec3 p[4];
    for (int i = 0; i < 4; ++i) p[i] = glm::dvec3(l.vertices[i]);
    const double omega = solid_angle(p[0], p[1], p[2]) + solid_angle(p[0], p[2], p[3]);
    EXPECT_NEAR(shade(s, l).r / omega, 1.0, 1e-6);
    // Phong with Ns = 1 and the light wholly on R's positive side: S = R_v·ω, and ∫ R_v·ω dω is
    // Lambert's ½ Σ θ_e R_v·γ_e about R_v (the closed form, written out here).
    const glm::dvec3 R = 2.0 * glm::dot(s.N, s.V) * s.N - s.V;
    s.Ns = 1;
    double lambert = 0;
    for (int i = 0; i < 4; ++i) {
        const glm::dvec3 a = p[i], b = p[(i + 1) % 4];
        const glm::dvec3 g = glm::cross(b, a);
        lambert +=
            0.5 * std::atan2(glm::length(g), glm::dot(a, b)) * glm::dot(R, g) / glm::length(g);
    }
    for (int i = 0; i < 4; ++i) ASSERT_GT(glm::dot(R, p[i]), 0.0);
    EXPECT_NEAR(shade(s, l, SpecularModel::Phong).r / lambert, 1.0, 1e-6);
}

TEST(AreaLight, ExactQuadratureResolvesANarrowLobe) {
    // Ns = 5000 Blinn-Phong under a big light: the lobe (≈ 0.04 rad wide about V mirrored, which
    // meets the light's plane y = 1 at x = −0.3) is a speck of it. Its integral equals the sampled
    // estimator's on a 64 × 64 grid over a 0.3 × 0.3 square around the peak (0.005 apart: ~8
    // points across the lobe, and S < 1e-6 outside the square).
    AreaLight l = rectangle({0, 1, 0}, {3, 0, 0}, {0, 0, 3}, 1.0, "exact");
    SurfacePoint s = point_at_origin({0, 1, 0}, {0.3, 1, 0});
    s.Kd = glm::dvec3(0);
    s.Ks = glm::dvec3(1);
    s.Ns = 5000;
    const double exact = shade(s, l).r;
    AreaLight fine = rectangle({-0.3, 1, 0}, {0.15, 0, 0}, {0, 0, 0.15}, 1.0, "sampled");
    fine.samples = 4096;
    EXPECT_GT(exact, 1e-4);
    EXPECT_NEAR(shade(s, fine).r / exact, 1.0, 1e-4);
}

TEST(AreaLight, SampledConvergesToExact) {
    AreaLight l = rectangle({0.5, 1.2, 0.2}, {0.6, 0, 0}, {0, 0.1, 0.4}, 1.0, "exact");
    SurfacePoint s = point_at_origin({0, 1, 0}, {-0.5, 1, 0});
    s.Kd = glm::dvec3(0);
    s.Ks = glm::dvec3(1);
    s.Ns = 30;
    const double exact = shade(s, l).r;
    double previous = 1e9;
    l.method = "sampled";
    for (int n : {4, 64, 1024}) {
        l.samples = n;
        const double err = std::abs(shade(s, l).r / exact - 1.0);
        EXPECT_LT(err, previous) << n;
        previous = err;
    }
    EXPECT_LT(previous, 1e-3);
}

// A specular-only point (N = +y, V in the xy-plane) at the LTC table's node (row, col):
// Ns = 2^x − 1, x = row/31 · log2(10001); N·V = 1 − (col/31)². No interpolation.
SurfacePoint specular_point_at_node(int row, int col) {
    const double u = col / 31.0, NoV = 1.0 - u * u;
    SurfacePoint s = point_at_origin({0, 1, 0}, {std::sqrt(1.0 - NoV * NoV), NoV, 0.0});
    s.Kd = glm::dvec3(0);
    s.Ks = glm::dvec3(1);
    s.Ns = std::exp2(row / 31.0 * std::log2(10001.0)) - 1.0;
    return s;
}

// The light's "ltc" specular at s over its exact quadrature's.
double ltc_over_exact(AreaLight l, const SurfacePoint& s) {
    l.method = "ltc";
    const double ltc = shade(s, l).r;
    l.method = "exact";
    const double exact = shade(s, l).r;
    EXPECT_GT(exact, 0.0);
    return ltc / exact;
}

// Under a light filling N's hemisphere, at the table node (row, col).
double ltc_over_exact_under_a_hemisphere_light(int row, int col) {
    return ltc_over_exact(rectangle({0, 1, 0}, {1e4, 0, 0}, {0, 0, 1e4}, 1.0),
                          specular_point_at_node(row, col));
}

TEST(AreaLight, LtcMatchesTheTableNormUnderAHemisphereLight) {
    // A light filling the hemisphere: ∫ D = 1, so LTC's specular is the table's norm, which the
    // fit computed as ∫ S over the hemisphere: the exact quadrature must agree. Row 20, N·V = 1.
    EXPECT_NEAR(ltc_over_exact_under_a_hemisphere_light(20, 0), 1.0, 1e-3);
}

TEST(AreaLight, LtcWithATiltedHorizonStillGivesTheLobesIntegralUnderAHemisphereLight) {
    // At an oblique view the table's d tilts the distribution's horizon: part of it falls below
    // N's and is clipped away, and the table's norm carries 1 / (the part above). A light
    // filling N's hemisphere must still give ∫ S. Row 5 (Ns ≈ 3.4, a wide lobe cut by the
    // horizon), column 20 (N·V = 1 − (20/31)²).
    EXPECT_NEAR(ltc_over_exact_under_a_hemisphere_light(5, 20), 1.0, 1e-3);
}

TEST(AreaLight, LtcReachesAWideLobeBeyondItsTiltedHorizonThroughNsOwnCosine) {
    // Node (5, 20) again: the table's d tilts the distribution's horizon up on V's side, where it
    // is 0, but the Blinn-Phong lobe of Ns ≈ 3.4 is not (S ≈ 0.07 at 20° above N's horizon
    // toward V: (N·H)^Ns with N·H ≈ 0.47). N's own clamped cosine (the table's k, weighted by the
    // diffuse integral) carries it: a small panel there gets LTC's specular within 20% of the
    // exact quadrature's, where the tilted distribution alone gives nothing (a relative error
    // of 1; docs/area_lights.md).
    const glm::dvec3 dir = glm::normalize(glm::dvec3(std::cos(0.35), std::sin(0.35), 0.0));
    const glm::dvec3 side = glm::normalize(glm::cross(-dir, glm::dvec3(0, 0, 1)));
    const AreaLight l = rectangle(dir, {0, 0, 0.15}, 0.15 * side, 1.0);
    EXPECT_NEAR(ltc_over_exact(l, specular_point_at_node(5, 20)), 1.0, 0.2);  // 1.05 (stop 28)
}

}  // namespace
}  // namespace clshade::reference
