// Watertightness of the rasterizer: shared edges and vertices are covered exactly once.
//
// The checks are exact, not statistical: a closed convex mesh in front of the camera covers every
// pixel centre inside its silhouette (the convex hull of its projected vertices) exactly twice and
// everything outside never; any closed mesh covers every pixel an even number of times; a flat
// grid covers every interior centre exactly once, including grids whose vertices sit exactly on
// pixel centres and pixel edges. Only centres within kMargin pixels of the true outline, where
// snapping may legitimately move it, are excused from the inside/outside part (never from the
// "0 or 2" part).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>

#include "host/raster/raster.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

constexpr double kMargin =
    0.01;  // pixels: snapping moves a vertex < 0.0002 px, float input a bit more

glm::dvec2 project(const CameraFrame& f, const glm::vec3& p) {
    glm::dvec3 d = glm::dvec3(p) - f.eye;
    double xv = glm::dot(d, f.right), yv = glm::dot(d, f.up), zv = glm::dot(d, f.forward);
    return {(xv / zv / f.tan_half_x + 1.0) * 0.5 * f.width,
            (1.0 - yv / zv / f.tan_half_y) * 0.5 * f.height};
}

double cross2(const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain; counter-clockwise in (x, y) coordinates.
std::vector<glm::dvec2> convex_hull(std::vector<glm::dvec2> p) {
    std::sort(p.begin(), p.end(),
              [](auto a, auto b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
    std::vector<glm::dvec2> h(2 * p.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross2(h[k - 2], h[k - 1], p[i]) <= 0) --k;
        h[k++] = p[i];
    }
    h.resize(k - 1);
    return h;
}

// Signed distance-like test against a CCW convex polygon: > m means at least m inside, < -m
// means at least m outside.
double hull_clearance(const std::vector<glm::dvec2>& hull, const glm::dvec2& q) {
    double best = 1e300;
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const glm::dvec2& a = hull[i];
        const glm::dvec2& b = hull[(i + 1) % hull.size()];
        double len = glm::length(b - a);
        if (len == 0.0) continue;
        best = std::min(best, cross2(a, b, q) / len);
    }
    return best;
}

struct ConvexCheck {
    long inside = 0, outside = 0, bad = 0;
    std::string first_bad;
};

// Checks a closed convex scene: count is 0 or 2 everywhere; 2 well inside the hull, 0 well out.
ConvexCheck check_convex(const Scene& scene) {
    CameraFrame f = make_camera_frame(scene.camera);
    std::vector<std::uint32_t> count = coverage_count(scene, f);
    std::vector<glm::dvec2> pts;
    for (const auto& p : scene.positions) pts.push_back(project(f, p));
    std::vector<glm::dvec2> hull = convex_hull(pts);
    ConvexCheck r;
    for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) {
            std::uint32_t c = count[static_cast<std::size_t>(y) * f.width + x];
            double clear = hull_clearance(hull, {x + 0.5, y + 0.5});
            bool ok = c == 0 || c == 2;
            if (clear > kMargin) {
                ok = ok && c == 2;
                ++r.inside;
            }
            if (clear < -kMargin) {
                ok = ok && c == 0;
                ++r.outside;
            }
            if (!ok && r.bad++ == 0) {
                std::ostringstream s;
                s << "pixel (" << x << ", " << y << ") count " << c << " clearance " << clear;
                r.first_bad = s.str();
            }
        }
    }
    return r;
}

// A random pose that keeps a unit-radius mesh in view, with a random camera.
Scene posed_scene(std::mt19937& rng, int kind) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::uniform_int_distribution<int> tris(20, 3000);
    Scene scene;
    glm::mat4 pose = glm::translate(glm::mat4(1.0f), glm::vec3(u(rng), u(rng), u(rng)) * 0.6f) *
                     meshes::random_rotation(rng);
    switch (kind % 4) {
        case 0:
            meshes::add_uv_sphere(scene, tris(rng), pose);
            break;
        case 1:
            meshes::add_cube(scene, glm::scale(pose, glm::vec3(0.6f)));
            break;
        case 2:  // an ellipsoid: non-uniform scale keeps it convex and makes slivers
            meshes::add_uv_sphere(
                scene, tris(rng),
                glm::scale(pose, glm::vec3(1.0f, 0.3f + 0.3f * (u(rng) + 1.0f), 0.15f)));
            break;
        default:
            meshes::add_uv_sphere(scene, 12 + (tris(rng) % 200), pose);
            break;  // coarse
    }
    std::uniform_int_distribution<int> size(40, 220);
    meshes::frame_camera(scene, size(rng), size(rng), 20.0f + 50.0f * (u(rng) + 1.0f),
                         glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.0f, 0.0f, 0.01f),
                         0.6f + 0.3f * u(rng));
    return scene;
}

TEST(RasterWatertight, ClosedConvexMeshesCoverEveryInteriorPixelExactlyTwice) {
    std::mt19937 rng(1234);
    long inside = 0, outside = 0;
    for (int i = 0; i < 160; ++i) {
        Scene scene = posed_scene(rng, i);
        ConvexCheck r = check_convex(scene);
        EXPECT_EQ(r.bad, 0) << "config " << i << " (" << scene.triangles.size() << " triangles, "
                            << scene.camera.width << "x" << scene.camera.height
                            << "): " << r.first_bad;
        inside += r.inside;
        outside += r.outside;
    }
    // The check must have looked at plenty of both kinds of pixel.
    EXPECT_GT(inside, 100000);
    EXPECT_GT(outside, 200000);
}

TEST(RasterWatertight, AxisAlignedIcospheresAndCubesCoverInteriorTwice) {
    // Axis-aligned views: many edges and vertices project onto exact pixel rows and columns, and
    // the cube's faces are seen exactly edge-on.
    for (int sub = 0; sub <= 3; ++sub) {
        for (int part = 0; part < 2; ++part) {
            Scene scene;
            if (part == 0) {
                meshes::add_icosphere(scene, sub);
            } else {
                meshes::add_cube(scene, glm::scale(glm::mat4(1.0f), glm::vec3(0.5f + 0.25f * sub)));
            }
            scene.camera.position = {0.0f, 0.0f, 6.0f};
            scene.camera.look_at = {0.0f, 0.0f, 0.0f};
            scene.camera.width = 64 + 16 * sub;
            scene.camera.height = 64;
            scene.camera.fov_y_deg = 30.0f;
            ConvexCheck r = check_convex(scene);
            EXPECT_EQ(r.bad, 0) << "subdivision " << sub << " part " << part << ": " << r.first_bad;
            EXPECT_GT(r.inside, 300);
        }
    }
}

TEST(RasterWatertight, ClosedNonConvexMeshesCoverEveryPixelAnEvenNumberOfTimes) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    long odd = 0, covered = 0, deep = 0;
    for (int i = 0; i < 40; ++i) {
        Scene scene;
        glm::mat4 pose = meshes::random_rotation(rng);
        meshes::add_torus(scene, 200 + 100 * i, 1.0f, 0.2f + 0.2f * (u(rng) + 1.0f), pose);
        if (i % 2)
            meshes::add_uv_sphere(scene, 500,
                                  glm::scale(pose, glm::vec3(0.5f)));  // interpenetrating
        meshes::frame_camera(scene, 160, 120, 40.0f,
                             glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 0.01f));
        std::vector<std::uint32_t> count = coverage_count(scene);
        for (std::uint32_t c : count) {
            odd += c % 2;
            covered += c > 0;
            deep += c >= 4;
        }
    }
    EXPECT_EQ(odd, 0);
    EXPECT_GT(covered, 50000);
    EXPECT_GT(deep, 1000);  // the torus really does overlap itself in many views
}

// A camera at the origin looking down -Z; world point for pixel coordinates (px, py) on z = -1.
struct FrontalSetup {
    Scene scene;
    CameraFrame frame;
    glm::vec3 at(double px, double py) const {
        double x = (2.0 * px / frame.width - 1.0) * frame.tan_half_x;
        double y = (1.0 - 2.0 * py / frame.height) * frame.tan_half_y;
        return {static_cast<float>(x), static_cast<float>(y), -1.0f};
    }
};

FrontalSetup frontal(int w, int h) {
    FrontalSetup s;
    s.scene.camera.position = {0, 0, 0};
    s.scene.camera.look_at = {0, 0, -1};
    s.scene.camera.up = {0, 1, 0};
    s.scene.camera.fov_y_deg = 50.0f;
    s.scene.camera.width = w;
    s.scene.camera.height = h;
    s.frame = make_camera_frame(s.scene.camera);
    return s;
}

TEST(RasterWatertight, GridOnPixelCentresAndEdgesCoversEachCentreOnceWithTopLeftRule) {
    // (origin, cell size) in pixels: vertices exactly on pixel centres (k + 0.5), exactly on
    // pixel edges (k), and mixtures, with unit, half and odd cells.
    struct Case {
        double x0, y0, cell;
        int nx, ny;
    };
    const Case cases[] = {{10.5, 8.5, 1.0, 40, 30}, {10.0, 8.0, 1.0, 40, 30},
                          {10.5, 8.0, 2.0, 20, 15}, {10.0, 8.5, 0.5, 80, 60},
                          {11.5, 9.5, 3.0, 13, 10}, {10.25, 8.75, 1.5, 25, 20},
                          {3.5, 2.5, 2.5, 20, 12}};
    for (const Case& c : cases) {
        for (int flip = 0; flip < 2; ++flip) {
            FrontalSetup s = frontal(64, 48);
            double x1 = c.x0 + c.cell * c.nx, y1 = c.y0 + c.cell * c.ny;
            glm::vec3 o = s.at(c.x0, c.y0);
            meshes::add_grid(s.scene, c.nx, c.ny, o, s.at(x1, c.y0) - o, s.at(c.x0, y1) - o,
                             flip == 1);
            std::vector<std::uint32_t> count = coverage_count(s.scene, s.frame);
            long bad = 0, ones = 0;
            for (int y = 0; y < 48; ++y) {
                for (int x = 0; x < 64; ++x) {
                    double px = x + 0.5, py = y + 0.5;
                    std::uint32_t got = count[static_cast<std::size_t>(y) * 64 + x];
                    // Top-left rule on the outline: left and top edges in, right and bottom out.
                    bool in = px >= c.x0 && px < x1 && py >= c.y0 && py < y1;
                    std::uint32_t want = in ? 1u : 0u;
                    if (got != want) ++bad;
                    ones += got == 1;
                }
            }
            EXPECT_EQ(bad, 0) << "grid at (" << c.x0 << ", " << c.y0 << ") cell " << c.cell
                              << " flip " << flip;
            EXPECT_GT(ones, 100);
        }
    }
}

TEST(RasterWatertight, JitteredFanGridCoversEachCentreExactlyOnce) {
    // Interior vertices jittered by up to 0.3 cells and snapped to pixel centres at random: many
    // fans of 6 triangles around a vertex sitting exactly on a sample.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    for (int trial = 0; trial < 20; ++trial) {
        FrontalSetup s = frontal(96, 80);
        const int n = 12;
        const double x0 = 4.0, y0 = 4.0, cell = 7.0;
        meshes::add_grid(s.scene, n, n, s.at(x0, y0), s.at(x0 + cell * n, y0) - s.at(x0, y0),
                         s.at(x0, y0 + cell * n) - s.at(x0, y0), trial % 2 == 0);
        for (int j = 1; j < n; ++j) {
            for (int i = 1; i < n; ++i) {
                double px = x0 + cell * (i + jitter(rng)), py = y0 + cell * (j + jitter(rng));
                if ((i + j + trial) % 3 == 0) {
                    px = std::floor(px) + 0.5;
                    py = std::floor(py) + 0.5;
                }
                s.scene.positions[static_cast<std::size_t>(j) * (n + 1) + i] = s.at(px, py);
            }
        }
        std::vector<std::uint32_t> count = coverage_count(s.scene, s.frame);
        long bad = 0;
        for (int y = 0; y < 80; ++y) {
            for (int x = 0; x < 96; ++x) {
                double px = x + 0.5, py = y + 0.5;
                bool in = px >= x0 && px < x0 + cell * n && py >= y0 && py < y0 + cell * n;
                bad += count[static_cast<std::size_t>(y) * 96 + x] != (in ? 1u : 0u);
            }
        }
        EXPECT_EQ(bad, 0) << "trial " << trial;
    }
}

TEST(RasterWatertight, TiltedGridsAtRandomPosesHaveNoCracksOrDoubleHits) {
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    long inside = 0;
    for (int trial = 0; trial < 60; ++trial) {
        Scene scene;
        glm::mat4 pose = meshes::random_rotation(rng);
        meshes::add_grid_target(scene, 50 + 60 * trial, pose);
        glm::vec3 n = glm::normalize(glm::vec3(pose * glm::vec4(0, 1, 0, 0)));
        // View from the side the normal points to, never edge-on.
        glm::vec3 dir = glm::normalize(n + 0.8f * glm::vec3(u(rng), u(rng), u(rng)));
        if (std::abs(glm::dot(dir, n)) < 0.2f) dir = n;
        meshes::frame_camera(scene, 150, 110, 45.0f, dir, 0.7f);
        CameraFrame f = make_camera_frame(scene.camera);
        std::vector<std::uint32_t> count = coverage_count(scene, f);
        std::vector<glm::dvec2> corners;
        for (glm::vec3 c :
             {glm::vec3(-1, 0, -1), glm::vec3(1, 0, -1), glm::vec3(1, 0, 1), glm::vec3(-1, 0, 1)}) {
            corners.push_back(project(f, glm::vec3(pose * glm::vec4(c, 1.0f))));
        }
        auto hull = convex_hull(corners);
        long bad = 0;
        for (int y = 0; y < f.height; ++y) {
            for (int x = 0; x < f.width; ++x) {
                std::uint32_t c = count[static_cast<std::size_t>(y) * f.width + x];
                double clear = hull_clearance(hull, {x + 0.5, y + 0.5});
                bool ok = c <= 1 && !(clear > kMargin && c != 1) && !(clear < -kMargin && c != 0);
                inside += clear > kMargin;
                bad += !ok;
            }
        }
        EXPECT_EQ(bad, 0) << "trial " << trial;
    }
    EXPECT_GT(inside, 50000);
}

TEST(RasterWatertight, GroundPlaneCrossingTheCameraPlaneIsClippedWithoutCracks) {
    // A large grid at y = -1 runs under and behind the camera: many triangles cross w = 0 and the
    // guard band, so the clipper builds the visible outline. Every pixel whose ray meets the grid
    // well inside its extent must be covered once; nothing twice.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int trial = 0; trial < 12; ++trial) {
        Scene scene;
        meshes::add_grid(scene, 40, 40, {-50, -1, 50}, {100, 0, 0}, {0, 0, -100});
        scene.camera.position = {u(rng) * 3.0f, 0.0f, u(rng) * 3.0f};
        scene.camera.look_at =
            scene.camera.position + glm::vec3(u(rng), -0.3f + 0.5f * u(rng), -1.0f);
        scene.camera.up = glm::vec3(0.4f * u(rng), 1.0f, 0.0f);
        scene.camera.width = 160;
        scene.camera.height = 120;
        scene.camera.fov_y_deg = 60.0f + 30.0f * u(rng);
        CameraFrame f = make_camera_frame(scene.camera);
        std::vector<std::uint32_t> count = coverage_count(scene, f);
        long bad = 0, expected_hits = 0;
        for (int y = 0; y < f.height; ++y) {
            for (int x = 0; x < f.width; ++x) {
                std::uint32_t c = count[static_cast<std::size_t>(y) * f.width + x];
                glm::dvec3 d = f.ray_direction(x + 0.5, y + 0.5);
                bool sure_hit = false, sure_miss = d.y > 1e-3;
                if (d.y < -1e-3) {
                    glm::dvec3 p = f.eye + d * ((-1.0 - f.eye.y) / d.y);
                    sure_hit = std::abs(p.x) < 49.0 && std::abs(p.z) < 49.0;
                    sure_miss = std::abs(p.x) > 51.0 || std::abs(p.z) > 51.0;
                }
                expected_hits += sure_hit;
                bad += c > 1 || (sure_hit && c != 1) || (sure_miss && c != 0);
            }
        }
        EXPECT_EQ(bad, 0) << "trial " << trial;
        EXPECT_GT(expected_hits, 1000) << "trial " << trial;
    }
}

TEST(RasterWatertight, CameraInsideAClosedSphereSeesItExactlyOnceEverywhere) {
    // Every ray from inside a closed convex mesh leaves it through exactly one triangle; the
    // triangles around and behind the eye are clipped and culled.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int trial = 0; trial < 12; ++trial) {
        Scene scene;
        meshes::add_uv_sphere(scene, 400 + 300 * trial, meshes::random_rotation(rng));
        scene.camera.position = glm::vec3(u(rng), u(rng), u(rng)) * 0.5f;
        scene.camera.look_at =
            scene.camera.position + glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0.01f, 0, 0);
        scene.camera.width = 120;
        scene.camera.height = 90;
        scene.camera.fov_y_deg = 30.0f + 40.0f * (u(rng) + 1.0f);
        std::vector<std::uint32_t> count = coverage_count(scene);
        long bad = 0;
        for (std::uint32_t c : count) bad += c != 1;
        EXPECT_EQ(bad, 0) << "trial " << trial;
    }
}

// The vertex pass's AVX2 form (four vertices at a time) gives the scalar form's bits: the same
// visibility buffer and the same perspective and orthographic depth maps, for a sphere whose
// vertices lie in front of, beside, across and behind the camera, far outside the guard band, and
// some that are not finite, with a vertex count that is no multiple of four (the scalar tail).
TEST(RasterVertexPass, Avx2AndScalarFormsGiveTheSameBits) {
    const bool before = use_avx2_vertex_pass(true);
    if (!avx2_vertex_pass_active()) {
        use_avx2_vertex_pass(before);
        GTEST_SKIP() << "no AVX2 on this CPU: only the scalar form runs";
    }
    Scene s = meshes::make_sphere_scene(20000, 160, 120);
    meshes::add_grid(s, 30, 30, {-50, -1, -50}, {100, 0, 0}, {0, 0, 100});  // crosses the eye
    meshes::update_bounds(s);  // (before the vertices below, which would set the near plane)
    const std::uint32_t first = std::uint32_t(s.positions.size());
    const float nan = std::nanf(""), inf = HUGE_VALF;
    s.positions.insert(s.positions.end(), {{1e30f, 0, -1},
                                           {0, -1e30f, -2},
                                           {nan, 0, -1},
                                           {0, inf, -1},
                                           {0.2f, 0.1f, 0.0f},
                                           {0, 0, 5},
                                           {0.1f, 0, -3}});
    for (std::uint32_t k = 0; k + 2 < 7; ++k) {
        Triangle t{};
        for (int c = 0; c < 3; ++c) {
            t.vertex[c] = first + k + std::uint32_t(c);
            t.normal[c] = Triangle::kNoNormal;
            t.texcoord[c] = Triangle::kNoTexcoord;
        }
        s.triangles.push_back(t);
    }
    ASSERT_NE(s.positions.size() % 4, 0u);
    DepthView v;
    v.eye = glm::dvec3(s.camera.position);
    v.forward = glm::normalize(glm::dvec3(s.camera.look_at) - v.eye);
    v.right = glm::normalize(glm::cross(v.forward, glm::dvec3(0, 1, 0)));
    v.up = glm::cross(v.right, v.forward);
    v.resolution = 257;
    v.scale = 128.5 / std::tan(glm::radians(40.0));
    DepthView o = v;  // and an orthographic view of the same
    o.orthographic = true;
    o.eye = v.eye - 3.0 * v.forward;
    o.scale = 128.5 / 3.0;
    o.range = 20.0;
    const VisibilityBuffer a = rasterize(s);
    const std::vector<float> da = rasterize_depth(s, v), oa = rasterize_depth(s, o);
    use_avx2_vertex_pass(false);
    EXPECT_FALSE(avx2_vertex_pass_active());
    const VisibilityBuffer b = rasterize(s);
    const std::vector<float> db = rasterize_depth(s, v), ob = rasterize_depth(s, o);
    use_avx2_vertex_pass(before);
    size_t ortho_covered = 0;
    for (float d : oa) ortho_covered += d != kDepthEmpty;
    EXPECT_GT(ortho_covered, oa.size() / 4);
    ASSERT_EQ(oa.size(), ob.size());
    EXPECT_EQ(0, std::memcmp(oa.data(), ob.data(), oa.size() * sizeof(float)));
    size_t covered = 0;
    for (std::uint32_t p : a.prim) covered += p != VisibilityBuffer::kMiss;
    EXPECT_GT(covered, a.prim.size() / 4);
    EXPECT_EQ(a.prim, b.prim);
    ASSERT_EQ(da.size(), db.size());
    EXPECT_EQ(0, std::memcmp(da.data(), db.data(), da.size() * sizeof(float)));
}

}  // namespace
}  // namespace clshade
