// Tests for reference::surface_point and reference::shade (SPEC §1, §3.1): the camera ray of a
// pixel against hand-computed hit points, normal interpolation, two-sided flip, numerical misses,
// and whole-image shading (background, coverage, determinism across thread counts).
// Scenes are built in code; nothing here reads a file.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "reference/reference.h"

namespace clshade::reference {
namespace {

constexpr std::uint32_t kNo = Triangle::kNoNormal;

void expect_vec_near(const glm::dvec3& got, const glm::dvec3& want, double tol) {
    EXPECT_NEAR(got.x, want.x, tol);
    EXPECT_NEAR(got.y, want.y, tol);
    EXPECT_NEAR(got.z, want.z, tol);
}

Camera camera(glm::vec3 position, glm::vec3 look_at, glm::vec3 up, float fov, int w, int h) {
    Camera c;
    c.position = position;
    c.look_at = look_at;
    c.up = up;
    c.fov_y_deg = fov;
    c.width = w;
    c.height = h;
    return c;
}

// One triangle, optional per-vertex normals, using material 1 (a non-default one) if given.
Scene one_triangle(const Camera& cam, glm::vec3 a, glm::vec3 b, glm::vec3 c,
                   std::vector<glm::vec3> normals = {}) {
    Scene scene;
    scene.camera = cam;
    scene.positions = {a, b, c};
    scene.normals = normals;
    scene.materials = {Material{}};
    Triangle t{};
    t.vertex[0] = 0, t.vertex[1] = 1, t.vertex[2] = 2;
    if (normals.size() == 3) {
        t.normal[0] = 0, t.normal[1] = 1, t.normal[2] = 2;
    } else {
        t.normal[0] = t.normal[1] = t.normal[2] = kNo;
    }
    t.material = 0;
    scene.triangles = {t};
    return scene;
}

// --- surface_point ----------------------------------------------------------------------------

TEST(SurfacePoint, PixelRayHitsKnownTriangleAtHandComputedPoint) {
    // Camera at (0,0,4) looking at the origin, fov 90° (tan 45° = 1), 8×4 (aspect 2).
    // Pixel (5,1): sx = 2·5.5/8 − 1 = 0.375, times aspect -> 0.75; sy = 1 − 2·1.5/4 = 0.25.
    // Ray direction ∝ (0.75, 0.25, −1) hits z = 0 at P = (3, 1, 0).
    // Triangle (0,0,0), (8,0,0), (0,8,0): barycentrics (1/2, 3/8, 1/8); vertex normals +Z, +X, +Y
    // interpolate to (3/8, 1/8, 1/2) ∝ (3, 1, 4) -> N = (3,1,4)/√26. V = (−3,−1,4)/√26.
    Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 8, 4), {0, 0, 0},
                               {8, 0, 0}, {0, 8, 0}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}});
    Material m;
    m.Ka = {0.1f, 0.2f, 0.3f};
    m.Kd = {0.4f, 0.5f, 0.6f};
    m.Ks = {0.7f, 0.8f, 0.9f};
    m.Ke = {0.25f, 0.5f, 0.75f};
    m.Ns = 32;
    m.illum = 1;
    scene.materials.push_back(m);
    scene.triangles[0].material = 1;

    const SurfacePoint s = surface_point(scene, 5, 1, 0);
    const double r26 = std::sqrt(26.0);
    expect_vec_near(s.P, {3, 1, 0}, 1e-9);
    expect_vec_near(s.N, {3 / r26, 1 / r26, 4 / r26}, 1e-9);
    expect_vec_near(s.V, {-3 / r26, -1 / r26, 4 / r26}, 1e-9);
    expect_vec_near(s.Ka, {0.1f, 0.2f, 0.3f}, 0);
    expect_vec_near(s.Kd, {0.4f, 0.5f, 0.6f}, 0);
    expect_vec_near(s.Ks, {0.7f, 0.8f, 0.9f}, 0);
    expect_vec_near(s.Ke, {0.25, 0.5, 0.75}, 0);
    EXPECT_EQ(s.Ns, 32.0);
    EXPECT_EQ(s.illum, 1);
}

TEST(SurfacePoint, DefaultMaterialValues) {
    // SPEC §3.1 defaults: Ka 0, Kd 0.8, Ks 0, Ns 1, illum 2.
    const Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 8, 4), {0, 0, 0},
                                     {8, 0, 0}, {0, 8, 0});
    const SurfacePoint s = surface_point(scene, 5, 1, 0);
    expect_vec_near(s.Ka, glm::dvec3(0.0), 0);
    expect_vec_near(s.Kd, glm::dvec3(0.8f), 0);
    expect_vec_near(s.Ks, glm::dvec3(0.0), 0);
    EXPECT_EQ(s.Ns, 1.0);
    EXPECT_EQ(s.illum, 2);
}

// Camera at (4,0,0) looking down −X: in a right-handed world with +Y up, image right is −Z.
// fov 90°, 4×4, pixel (3,2): sx = 0.75, sy = −0.25, direction ∝ (−1, −0.25, −0.75) hits x = 0 at
// P = (0, −1, −3). V = (4, 1, 3)/√26. The triangle lies in x = 0 and contains P.
const glm::vec3 kA{0, -10, -10}, kB{0, 10, -10}, kC{0, 0, 10};

TEST(SurfacePoint, CameraIsRightHandedWithYDown) {
    const Scene scene = one_triangle(camera({4, 0, 0}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), kA, kB, kC);
    const SurfacePoint s = surface_point(scene, 3, 2, 0);
    const double r26 = std::sqrt(26.0);
    expect_vec_near(s.P, {0, -1, -3}, 1e-9);
    expect_vec_near(s.V, {4 / r26, 1 / r26, 3 / r26}, 1e-9);
    // Geometric normal: (B − A) × (C − A) = (0,20,0) × (0,10,20) = (400, 0, 0) -> +X, faces the
    // eye.
    expect_vec_near(s.N, {1, 0, 0}, 1e-12);
}

TEST(SurfacePoint, UpIsOnlyAHint) {
    // An up hint tilted toward the view direction spans the same plane with the view: same ray.
    const Scene scene =
        one_triangle(camera({4, 0, 0}, {0, 0, 0}, {0.5f, 1, 0}, 90, 4, 4), kA, kB, kC);
    expect_vec_near(surface_point(scene, 3, 2, 0).P, {0, -1, -3}, 1e-9);
}

TEST(SurfacePoint, GeometricNormalIsFlippedTowardTheEye) {
    // Reversed winding: (C − A) × (B − A) = −X, facing away from the eye -> flipped to +X.
    const Scene scene = one_triangle(camera({4, 0, 0}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), kA, kC, kB);
    const SurfacePoint s = surface_point(scene, 3, 2, 0);
    expect_vec_near(s.P, {0, -1, -3}, 1e-9);
    expect_vec_near(s.N, {1, 0, 0}, 1e-12);
}

TEST(SurfacePoint, VertexNormalsAreFlippedTowardTheEye) {
    const Scene scene = one_triangle(camera({4, 0, 0}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), kA, kB, kC,
                                     {{-1, 0, 0}, {-1, 0, 0}, {-1, 0, 0}});
    expect_vec_near(surface_point(scene, 3, 2, 0).N, {1, 0, 0}, 1e-12);
}

TEST(SurfacePoint, NumericalMissUsesThePlaneIntersection) {
    // Camera (0,0,4), fov 90°, 4×4, pixel (2,1): ray ∝ (0.25, 0.25, −1) meets z = 0 at (1,1,0),
    // outside the triangle (0,0,0), (0.9,0,0), (0,0.9,0). The convention (docs/design.md) keeps
    // P on the pixel's ray: the plane intersection (1, 1, 0), barycentrics unclamped.
    const Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), {0, 0, 0},
                                     {0.9f, 0, 0}, {0, 0.9f, 0});
    const SurfacePoint s = surface_point(scene, 2, 1, 0);
    expect_vec_near(s.P, {1, 1, 0}, 1e-6);
    expect_vec_near(s.N, {0, 0, 1}, 1e-12);
}

TEST(SurfacePoint, RayParallelToTriangleGivesCentroidNotNaN) {
    // 3×3 image, pixel (2,1): sy = 0, so the ray lies in the plane y = 0, as does the triangle.
    const Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 3, 3), {-1, 0, -1},
                                     {1, 0, -1}, {0, 0, 1});
    const SurfacePoint s = surface_point(scene, 2, 1, 0);
    expect_vec_near(s.P, {0, 0, -1.0 / 3.0}, 1e-9);
    EXPECT_NEAR(glm::length(s.N), 1.0, 1e-12);
    EXPECT_NEAR(glm::length(s.V), 1.0, 1e-12);
    EXPECT_GE(glm::dot(s.N, s.V), 0.0);
}

TEST(SurfacePoint, DegenerateTriangleStaysFinite) {
    const Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), {0, 0, 0},
                                     {1, 1, 0}, {2, 2, 0});
    const SurfacePoint s = surface_point(scene, 2, 1, 0);
    for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(s.P[k]));
        EXPECT_TRUE(std::isfinite(s.N[k]));
    }
    EXPECT_NEAR(glm::length(s.N), 1.0, 1e-12);
}

TEST(SurfacePoint, BadTriangleIndexThrows) {
    const Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 4, 4), {0, 0, 0},
                                     {1, 0, 0}, {0, 1, 0});
    EXPECT_THROW(surface_point(scene, 0, 0, 1), std::out_of_range);
}

// --- shade ------------------------------------------------------------------------------------

// Camera (0,0,4) looking at the origin, fov 90°, 2×1 (aspect 2). Pixel (0,0): sx = −0.5 · 2 = −1,
// sy = 0, ray ∝ (−1, 0, −1) hits z = 0 at P = (−4, 0, 0). A big triangle in z = 0 facing +Z.
// Lights: directional straight down −Z (radiance 1) -> 0.8 · 1 = 0.8; point light at (−4,0,2)
// with I = 8: d = 2, E = 2, N·vL = 1 -> 0.8 · 2 = 1.6. L = 2.4 (default material, Kd = 0.8).
Scene two_pixel_scene() {
    Scene scene = one_triangle(camera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 90, 2, 1), {-10, -10, 0},
                               {10, -10, 0}, {0, 10, 0});
    DirectionalLight dir;
    dir.direction = {0, 0, -1};
    dir.radiance = glm::vec3(1);
    PointLight pt;
    pt.position = {-4, 0, 2};
    pt.intensity = glm::vec3(8);
    scene.lights = {dir, pt};
    scene.background = {0.1f, 0.2f, 0.3f};
    return scene;
}

TEST(Shade, CoveredPixelIsShadedAndUncoveredIsBackground) {
    const Scene scene = two_pixel_scene();
    VisibilityBuffer vis;
    vis.width = 2, vis.height = 1;
    vis.prim = {0, VisibilityBuffer::kMiss};
    const Image img = shade(scene, vis, 1);
    ASSERT_EQ(img.width, 2);
    ASSERT_EQ(img.height, 1);
    ASSERT_EQ(img.rgb.size(), 6u);
    ASSERT_EQ(img.covered.size(), 2u);
    EXPECT_EQ(img.covered[0], 1);
    EXPECT_EQ(img.covered[1], 0);
    EXPECT_NEAR(img.rgb[0], 2.4, 1e-6);
    EXPECT_NEAR(img.rgb[1], 2.4, 1e-6);
    EXPECT_NEAR(img.rgb[2], 2.4, 1e-6);
    EXPECT_EQ(img.rgb[3], 0.1f);
    EXPECT_EQ(img.rgb[4], 0.2f);
    EXPECT_EQ(img.rgb[5], 0.3f);
}

TEST(Shade, DeterministicAcrossThreadCounts) {
    // 37×23 image, every pixel "covered" by the big triangle except a checker of misses.
    Scene scene = two_pixel_scene();
    scene.camera.width = 37;
    scene.camera.height = 23;
    scene.materials[0].Ks = glm::vec3(0.5f);
    scene.materials[0].Ns = 20;
    VisibilityBuffer vis;
    vis.width = 37, vis.height = 23;
    for (int y = 0; y < 23; ++y)
        for (int x = 0; x < 37; ++x)
            vis.prim.push_back((x * 7 + y * 3) % 5 == 0 ? VisibilityBuffer::kMiss : 0u);
    const Image one = shade(scene, vis, 1);
    for (int threads : {0, 2, 3, 23, 64}) {
        SCOPED_TRACE(threads);
        const Image many = shade(scene, vis, threads);
        EXPECT_EQ(many.rgb, one.rgb);
        EXPECT_EQ(many.covered, one.covered);
    }
    // Spot check: the shaded value is radiance at the surface point of that pixel.
    const glm::dvec3 L = radiance(surface_point(scene, 11, 7, 0), scene);
    const size_t i = (7 * 37 + 11) * 3;
    EXPECT_EQ(one.rgb[i], L.r);
    EXPECT_EQ(one.rgb[i + 2], L.b);
}

TEST(Shade, BadTriangleIndexThrowsFromAnyThread) {
    Scene scene = two_pixel_scene();
    scene.camera.width = 4;
    scene.camera.height = 4;
    VisibilityBuffer vis;
    vis.width = 4, vis.height = 4;
    vis.prim.assign(16, 0u);
    vis.prim[13] = 5;  // no such triangle
    EXPECT_THROW(shade(scene, vis, 1), std::out_of_range);
    EXPECT_THROW(shade(scene, vis, 4), std::out_of_range);
}

TEST(Shade, VisibilitySizeMustMatchCamera) {
    const Scene scene = two_pixel_scene();
    VisibilityBuffer vis;
    vis.width = 3, vis.height = 1;
    vis.prim.assign(3, VisibilityBuffer::kMiss);
    EXPECT_THROW(shade(scene, vis, 1), std::invalid_argument);
}

TEST(Shade, EnvironmentLightWithoutALoadedMapThrows) {
    Scene scene = two_pixel_scene();
    EnvironmentLight env;
    scene.lights.push_back(env);
    VisibilityBuffer vis;
    vis.width = 2, vis.height = 1;
    vis.prim = {0, VisibilityBuffer::kMiss};
    EXPECT_THROW(shade(scene, vis, 2), std::invalid_argument);
}

}  // namespace
}  // namespace clshade::reference
