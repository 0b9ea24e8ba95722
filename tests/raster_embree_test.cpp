// The visibility buffer against an independent Embree ray cast of the same pixel-centre rays,
// plus the depth rule, determinism and robustness of the rasterizer.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "host/raster/raster.h"
#include "host/raster/raster_embree.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

constexpr std::uint32_t kMiss = VisibilityBuffer::kMiss;

struct Agreement {
    double fraction = 0;  // pixels with the same primID (miss == miss counts)
    long hits = 0;        // pixels Embree saw geometry at
};

Agreement compare_with_embree(const Scene& scene) {
    CameraFrame f = make_camera_frame(scene.camera);
    VisibilityBuffer raster = rasterize(scene, f);
    EmbreeCaster caster(scene);
    VisibilityBuffer embree = caster.trace(f, 2);
    EXPECT_EQ(raster.width, embree.width);
    EXPECT_EQ(raster.height, embree.height);
    EXPECT_EQ(raster.prim.size(), embree.prim.size());
    Agreement a;
    long same = 0;
    for (std::size_t i = 0; i < raster.prim.size(); ++i) {
        same += raster.prim[i] == embree.prim[i];
        a.hits += embree.prim[i] != kMiss;
    }
    a.fraction = static_cast<double>(same) / static_cast<double>(raster.prim.size());
    return a;
}

void set_camera(Scene& s, glm::vec3 pos, glm::vec3 at, int w, int h, float fov) {
    s.camera.position = pos;
    s.camera.look_at = at;
    s.camera.up = {0, 1, 0};
    s.camera.width = w;
    s.camera.height = h;
    s.camera.fov_y_deg = fov;
}

TEST(RasterVsEmbree, SphereAgrees) {
    Scene scene;
    meshes::add_uv_sphere(scene, 20000);
    meshes::frame_camera(scene, 640, 480, 40.0f, {0.3f, 0.4f, 1.0f}, 1.2f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_GT(a.hits, 640 * 480 / 4);
}

TEST(RasterVsEmbree, TorusAgrees) {
    Scene scene;
    meshes::add_torus(scene, 30000, 1.0f, 0.4f,
                      glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(1, 0, 0.3f)));
    meshes::frame_camera(scene, 640, 480, 40.0f, {0.2f, 0.9f, 1.0f}, 1.1f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_GT(a.hits, 640 * 480 / 5);
}

TEST(RasterVsEmbree, InterpenetratingMeshesAgree) {
    // Intersection curves are where a wrong (say, screen-linear) depth would show.
    Scene scene;
    meshes::add_uv_sphere(scene, 8000);
    meshes::add_uv_sphere(
        scene, 8000,
        glm::scale(glm::translate(glm::mat4(1.0f), {0.8f, 0.2f, 0.1f}), glm::vec3(0.8f)));
    meshes::add_cube(scene, glm::rotate(glm::translate(glm::mat4(1.0f), {-0.6f, -0.3f, 0.4f}), 0.5f,
                                        glm::vec3(1, 1, 0)) *
                                glm::scale(glm::mat4(1.0f), glm::vec3(0.6f)));
    meshes::add_torus(scene, 6000, 1.2f, 0.15f,
                      glm::rotate(glm::mat4(1.0f), 1.2f, glm::vec3(1, 0, 0)));
    meshes::add_grid_target(scene, 2000,
                            glm::translate(glm::mat4(1.0f), {0, -0.5f, 0}) *
                                glm::scale(glm::mat4(1.0f), glm::vec3(2.0f)));
    meshes::frame_camera(scene, 640, 480, 45.0f, {0.5f, 0.6f, 1.0f}, 1.0f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_GT(a.hits, 640 * 480 / 8);
}

TEST(RasterVsEmbree, CameraInsideSphereAgrees) {
    // Triangles around and behind the eye: near-plane and guard-band clipping, culling.
    Scene scene;
    meshes::add_uv_sphere(scene, 5000, glm::scale(glm::mat4(1.0f), glm::vec3(3.0f)));
    meshes::add_torus(scene, 4000, 1.0f, 0.3f);  // something in front, as well
    set_camera(scene, {0.3f, 0.4f, 1.7f}, {0.0f, 0.0f, 0.0f}, 480, 320, 90.0f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_EQ(a.hits, 480 * 320);
}

TEST(RasterVsEmbree, GroundCrossingTheCameraPlaneAgrees) {
    Scene scene;
    meshes::add_grid(scene, 30, 30, {-40, -1, 40}, {80, 0, 0}, {0, 0, -80});
    meshes::add_uv_sphere(scene, 3000, glm::translate(glm::mat4(1.0f), {0.0f, -0.2f, -4.0f}));
    // A wall beside the eye, running from behind it to in front of it.
    meshes::add_grid(scene, 7, 5, {-3, -1, 2}, {0, 0, -8}, {0, 4, 0});
    set_camera(scene, {-2.5f, 0.2f, 0.0f}, {0.5f, -0.3f, -4.0f}, 480, 320, 75.0f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_GT(a.hits, 480 * 320 / 3);
}

TEST(RasterVsEmbree, DenseMeshAgrees) {
    // Sub-pixel triangles: the tiny-triangle fragment path does nearly all the work.
    Scene scene;
    meshes::add_uv_sphere(scene, 300000);
    meshes::frame_camera(scene, 320, 240, 40.0f, {0.3f, 0.4f, 1.0f}, 1.2f);
    Agreement a = compare_with_embree(scene);
    EXPECT_GE(a.fraction, 0.999);
    EXPECT_GT(a.hits, 320 * 240 / 4);
}

// Two axis-aligned squares facing the camera, `near_first` deciding the index order.
Scene two_squares(bool near_first) {
    Scene scene;
    meshes::ensure_default_material(scene);
    auto square = [&](float z, float half) {
        meshes::add_grid(scene, 1, 1, {-half, -half, z}, {2 * half, 0, 0}, {0, 2 * half, 0});
    };
    if (near_first) {
        square(-2.0f, 0.5f);
        square(-3.0f, 1.0f);
    } else {
        square(-3.0f, 1.0f);
        square(-2.0f, 0.5f);
    }
    set_camera(scene, {0, 0, 0}, {0, 0, -1}, 64, 64, 60.0f);
    return scene;
}

TEST(RasterDepth, NearerOfTwoOverlappingTrianglesWinsInEitherOrder) {
    for (bool near_first : {true, false}) {
        Scene scene = two_squares(near_first);
        VisibilityBuffer vb = rasterize(scene);
        std::uint32_t centre = vb.at(32, 32), edge = vb.at(32, 16);
        // Triangles 0,1 are the first square, 2,3 the second.
        std::uint32_t near_base = near_first ? 0u : 2u, far_base = near_first ? 2u : 0u;
        EXPECT_TRUE(centre == near_base || centre == near_base + 1) << "centre " << centre;
        EXPECT_TRUE(edge == far_base || edge == far_base + 1) << "edge " << edge;
        EXPECT_EQ(vb.at(0, 0), kMiss);
    }
}

TEST(RasterDepth, IntersectingTrianglesSplitAtTheirIntersectionLine) {
    // Two large triangles crossing along x = 0: left of it triangle 0 is nearer, right of it 1.
    Scene scene;
    meshes::ensure_default_material(scene);
    scene.positions = {{-4, -4, -1}, {4, -4, -5}, {0, 4, -3},
                       {-4, -4, -5}, {4, -4, -1}, {0, 4, -3}};
    scene.normals = scene.positions;
    scene.triangles = {Triangle{{0, 1, 2}, {0, 1, 2}, 0}, Triangle{{3, 4, 5}, {3, 4, 5}, 0}};
    set_camera(scene, {0, 0, 0}, {0, 0, -1}, 101, 51, 60.0f);
    VisibilityBuffer vb = rasterize(scene);
    for (int y = 15; y < 36; ++y) {
        EXPECT_EQ(vb.at(30, y), 0u) << y;
        EXPECT_EQ(vb.at(70, y), 1u) << y;
        EXPECT_EQ(vb.at(49, y), 0u) << y;  // one pixel either side of the line
        EXPECT_EQ(vb.at(51, y), 1u) << y;
    }
}

TEST(RasterDepth, ExactDepthTieGoesToTheLowerTriangleIndex) {
    Scene scene;
    meshes::ensure_default_material(scene);
    scene.positions = {{-1, -1, -2}, {1, -1, -2}, {0, 1, -2}};
    scene.normals = scene.positions;
    Triangle t{{0, 1, 2}, {0, 1, 2}, 0}, reversed{{2, 1, 0}, {2, 1, 0}, 0};
    scene.triangles = {reversed, t, reversed, t};  // four copies of the same triangle
    set_camera(scene, {0, 0, 0}, {0, 0, -1}, 48, 48, 60.0f);
    for (int threads : {1, 3}) {
        RasterOptions o;
        o.threads = threads;
        VisibilityBuffer vb = rasterize(scene, o);
        long covered = 0;
        for (std::uint32_t p : vb.prim) {
            EXPECT_TRUE(p == 0u || p == kMiss);
            covered += p == 0u;
        }
        EXPECT_GT(covered, 100);
    }
}

TEST(RasterDeterminism, IdenticalBuffersForOneTwoAndSevenThreads) {
    Scene scene;
    meshes::add_uv_sphere(scene, 30000);
    meshes::add_torus(scene, 20000, 1.1f, 0.3f,
                      glm::rotate(glm::mat4(1.0f), 0.9f, glm::vec3(1, 0, 0)));
    meshes::add_uv_sphere(
        scene, 50000,
        glm::scale(glm::translate(glm::mat4(1.0f), {0.5f, 0.5f, 0.5f}), glm::vec3(0.5f)));
    // Duplicated triangles make exact depth ties, so the tie rule is exercised too.
    std::size_t n = scene.triangles.size();
    for (std::size_t i = 0; i < n; i += 7) scene.triangles.push_back(scene.triangles[i]);
    meshes::frame_camera(scene, 333, 217, 40.0f, {0.3f, 0.4f, 1.0f}, 1.1f);
    std::vector<std::vector<std::uint32_t>> buffers, counts;
    for (int threads : {1, 2, 7}) {
        RasterOptions o;
        o.threads = threads;
        buffers.push_back(rasterize(scene, o).prim);
        counts.push_back(coverage_count(scene, o));
    }
    EXPECT_TRUE(buffers[0] == buffers[1]);
    EXPECT_TRUE(buffers[0] == buffers[2]);
    EXPECT_TRUE(counts[0] == counts[1]);
    EXPECT_TRUE(counts[0] == counts[2]);
    long covered = 0;
    for (std::uint32_t p : buffers[0]) covered += p != kMiss;
    EXPECT_GT(covered, 333 * 217 / 6);
}

TEST(RasterRobustness, EmptySceneIsAllMiss) {
    Scene scene;
    set_camera(scene, {0, 0, 3}, {0, 0, 0}, 37, 23, 40.0f);
    VisibilityBuffer vb = rasterize(scene);
    ASSERT_EQ(vb.width, 37);
    ASSERT_EQ(vb.height, 23);
    ASSERT_EQ(vb.prim.size(), 37u * 23u);
    for (std::uint32_t p : vb.prim) EXPECT_EQ(p, kMiss);
    for (std::uint32_t c : coverage_count(scene)) EXPECT_EQ(c, 0u);
    EmbreeCaster caster(scene);
    VisibilityBuffer eb = caster.trace(make_camera_frame(scene.camera), 3);
    EXPECT_TRUE(eb.prim == vb.prim);
}

TEST(RasterRobustness, DegenerateAndUnusableTrianglesCoverNothing) {
    Scene scene;
    meshes::ensure_default_material(scene);
    const float nan = std::numeric_limits<float>::quiet_NaN(),
                inf = std::numeric_limits<float>::infinity();
    scene.positions = {{-1, -1, -2}, {1, -1, -2},  {0, 1, -2},  // 0-2: one good triangle's corners
                       {-1, 0, -2},  {0, 0, -2},   {1, 0, -2},  // 3-5: collinear
                       {0, 0, 2},    {1, 0, 2},    {0, 1, 2},   // 6-8: behind the eye
                       {nan, 0, -2}, {inf, 1, -2},              // 9-10: not finite
                       {0, 0, 0}};                              // 11: the eye itself
    scene.normals = {{0, 0, 1}};
    auto tri = [](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        return Triangle{
            {a, b, c}, {Triangle::kNoNormal, Triangle::kNoNormal, Triangle::kNoNormal}, 0};
    };
    scene.triangles = {tri(3, 4, 5),  tri(0, 0, 1),  tri(2, 2, 2),   tri(6, 7, 8),   tri(9, 1, 2),
                       tri(10, 0, 1), tri(11, 0, 1), tri(11, 11, 4), tri(0, 1, 999), tri(0, 1, 2)};
    set_camera(scene, {0, 0, 0}, {0, 0, -1}, 64, 48, 60.0f);
    VisibilityBuffer vb = rasterize(scene);
    std::vector<std::uint32_t> count = coverage_count(scene);
    long good = 0;
    for (std::size_t i = 0; i < vb.prim.size(); ++i) {
        // Only the last (good) triangle may show; the one through the eye (6) is seen edge-on.
        EXPECT_TRUE(vb.prim[i] == kMiss || vb.prim[i] == 9u) << vb.prim[i];
        good += vb.prim[i] == 9u;
        EXPECT_LE(count[i], 1u);
    }
    EXPECT_GT(good, 200);
}

TEST(RasterRobustness, TinyAndOddSizedImagesWork) {
    Scene scene;
    meshes::add_uv_sphere(scene, 500);
    for (auto [w, h] : {std::pair{1, 1}, std::pair{1, 300}, std::pair{300, 1}, std::pair{33, 65}}) {
        // Not level with the equator: there a whole pixel row lies exactly on shared edges,
        // where the fill rule and Embree may legitimately pick different neighbours.
        meshes::frame_camera(scene, w, h, 40.0f, {0.1f, 0.2f, 1.0f}, 1.0f);
        VisibilityBuffer vb = rasterize(scene);
        EmbreeCaster caster(scene);
        VisibilityBuffer eb = caster.trace(make_camera_frame(scene.camera), 2);
        ASSERT_EQ(vb.prim.size(), static_cast<std::size_t>(w) * h);
        long diff = 0;
        for (std::size_t i = 0; i < vb.prim.size(); ++i) diff += vb.prim[i] != eb.prim[i];
        EXPECT_LE(diff, 1) << w << "x" << h;
    }
}

TEST(EmbreeCaster, ReportsBuildTimeAndHitsTheRightTriangle) {
    Scene scene = two_squares(true);
    EmbreeCaster caster(scene);
    EXPECT_GE(caster.build_ms(), 0.0);
    VisibilityBuffer vb = caster.trace(make_camera_frame(scene.camera), 1);
    EXPECT_TRUE(vb.at(32, 32) == 0u || vb.at(32, 32) == 1u);
    EXPECT_TRUE(vb.at(32, 16) == 2u || vb.at(32, 16) == 3u);
    EXPECT_EQ(vb.at(0, 0), kMiss);
}

}  // namespace
}  // namespace clshade
