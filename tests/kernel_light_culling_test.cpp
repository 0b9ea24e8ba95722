// SPEC §3.7: clustered light culling (host/gpu/light_culling.*, the culled loops of
// kernels/shade.cl). The lists may drop only lights that contribute exactly 0, and they keep the
// records' order, so a culled frame is the same bits as the brute-force one ("light_culling":
// "off"); both are within rel 1e-3 of the reference, which loops over every light.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "host/gpu/device_scene.h"
#include "host/gpu/light_culling.h"
#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "host/validate/metrics.h"
#include "loaders/camera.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

CullSphere sphere(float x, float y, float z, float r) {
    LightBounds b;
    b.infinite = false;
    b.center = {x, y, z};
    b.radius = r;
    return cull_sphere(b);
}

// --- the lists, on the host ----------------------------------------------------------------------

TEST(CullSphere, TouchingTheBoxCountsAndTheMarginIsSmall) {
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    // A light whose range ends exactly on the box's face (its window is 0 there, but the kernel's
    // float d may fall a rounding short): kept.
    EXPECT_TRUE(sphere_meets_box(sphere(2, 0.5f, 0.5f, 1), lo, hi));
    EXPECT_TRUE(sphere_meets_box(sphere(1.5f, 1.5f, 1.5f, 0.87f), lo, hi));  // a corner, √0.75
    // A hair beyond the margin (0.5% of the radius): dropped.
    EXPECT_FALSE(sphere_meets_box(sphere(2.01f, 0.5f, 0.5f, 1), lo, hi));
    EXPECT_FALSE(sphere_meets_box(sphere(1.5f, 1.5f, 1.5f, 0.85f), lo, hi));
    // Inside, and a box around the sphere.
    EXPECT_TRUE(sphere_meets_box(sphere(0.5f, 0.5f, 0.5f, 0.01f), lo, hi));
    EXPECT_TRUE(sphere_meets_box(sphere(0.5f, 0.5f, 0.5f, 100), lo, hi));
    // Everywhere and nowhere.
    EXPECT_TRUE(sphere_meets_box(cull_sphere(LightBounds{}), lo, hi));
    LightBounds none;
    none.infinite = false;
    none.none = true;
    EXPECT_FALSE(sphere_meets_box(cull_sphere(none), lo, hi));
}

// 3000 spheres, 2% everywhere and 2% nowhere; the others' radii from `radius`, centres in a
// 40 × 10 × 40 box (some far outside the queries' boxes).
std::vector<CullSphere> grid_test_spheres(std::mt19937& rng,
                                          const std::function<float(float)>& radius) {
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<CullSphere> spheres;
    for (int i = 0; i < 3000; ++i) {
        const float k = u(rng);
        if (k < 0.02f) {
            spheres.push_back(cull_sphere(LightBounds{}));  // everywhere
        } else if (k < 0.04f) {
            LightBounds none;
            none.infinite = false;
            none.none = true;
            spheres.push_back(cull_sphere(none));
        } else {
            const float x = 40 * u(rng) - 20, y = 10 * u(rng) - 5, z = 40 * u(rng) - 20;
            spheres.push_back(sphere(x, y, z, radius(u(rng))));
        }
    }
    return spheres;
}

// Every query of `grid` (built from `spheres`) against brute force, in positions.
void expect_queries_match(const std::vector<CullSphere>& spheres, const LightGrid& grid,
                          std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0, 1);
    // The device order: a permutation, the Everywhere records first and the Nowhere ones
    // last, each in record order.
    const std::vector<std::uint32_t>& order = grid.order();
    ASSERT_EQ(order.size(), spheres.size());
    std::vector<std::uint32_t> position(spheres.size(), ~0u);
    for (size_t k = 0; k < order.size(); ++k) {
        ASSERT_LT(order[k], spheres.size());
        ASSERT_EQ(position[order[k]], ~0u) << "record " << order[k] << " stored twice";
        position[order[k]] = std::uint32_t(k);
    }
    for (size_t k = 1; k < order.size(); ++k) {
        const auto rank = [&](size_t i) {
            return spheres[order[i]].kind == CullSphere::Everywhere ? 0
                   : spheres[order[i]].kind == CullSphere::Bounded  ? 1
                                                                    : 2;
        };
        ASSERT_LE(rank(k - 1), rank(k)) << "position " << k;
        if (rank(k) != 1 && rank(k - 1) == rank(k)) {
            ASSERT_LT(order[k - 1], order[k]);
        }
    }
    std::vector<std::uint32_t> got;
    for (int q = 0; q < 200; ++q) {
        float lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            const float c = 50 * u(rng) - 25, h = q % 3 == 0 ? 0 : 3 * u(rng) * u(rng);
            lo[a] = c - h;
            hi[a] = c + h;
        }
        std::vector<std::uint32_t> want;  // the positions of the spheres that meet the box
        for (size_t i = 0; i < spheres.size(); ++i)
            if (sphere_meets_box(spheres[i], lo, hi)) want.push_back(position[i]);
        std::sort(want.begin(), want.end());
        got.clear();
        grid.query(lo, hi, got);
        ASSERT_EQ(got, want) << "cell " << grid.cell_size() << ", query " << q;
    }
}

TEST(LightGrid, QueryIsTheSortedListOfEveryMeetingSphere) {
    std::mt19937 rng(5);
    // Radii over two decades, log-uniform.
    const std::vector<CullSphere> spheres =
        grid_test_spheres(rng, [](float t) { return 0.05f * std::pow(100.0f, t); });
    for (double cell : {0.0, 0.3, 7.0}) {
        LightGrid grid(spheres, cell);
        // Several levels of the hierarchy hold spheres (one, where the base cell is larger than
        // every radius).
        if (cell < 5) {
            EXPECT_GT(grid.levels(), 2u) << "cell " << cell;
        }
        expect_queries_match(spheres, grid, rng);
    }
}

TEST(LightGrid, LevelsWithFewSpheresMergeIntoTheNextAndQueriesStayExact) {
    // 98% of the radii in [1, 2], the rest spread over 0.01 … 0.3: the small ones' levels hold
    // under 1/32 of the spheres even together, and hand them up to the large ones' levels.
    std::mt19937 rng(6);
    const std::vector<CullSphere> spheres = grid_test_spheres(rng, [](float t) {
        return t < 0.02f ? 0.01f * std::pow(30.0f, t / 0.02f) : 1.0f + (t - 0.02f) / 0.98f;
    });
    LightGrid grid(spheres);
    EXPECT_LE(grid.levels(), 2u);
    expect_queries_match(spheres, grid, rng);
}

TEST(LightGrid, SingleSphereAndSphereAtAGridBoundary) {
    // One light: a grid of one cell; a box exactly on its reach's edge is in.
    LightGrid one({sphere(0, 0, 0, 1)});
    std::vector<std::uint32_t> got;
    const float lo[3] = {1, -0.1f, -0.1f}, hi[3] = {1.2f, 0.1f, 0.1f};
    one.query(lo, hi, got);
    EXPECT_EQ(got, std::vector<std::uint32_t>{0});
    got.clear();
    const float far_lo[3] = {5, 5, 5}, far_hi[3] = {6, 6, 6};
    one.query(far_lo, far_hi, got);
    EXPECT_TRUE(got.empty());
    // Two lights whose spheres meet exactly at a cell boundary (cell 1, boundary x = 1): a point
    // box on the boundary sees both.
    LightGrid two({sphere(0.5f, 0.5f, 0.5f, 0.5f), sphere(1.5f, 0.5f, 0.5f, 0.5f)}, 1.0);
    got.clear();
    const float b[3] = {1, 0.5f, 0.5f};
    two.query(b, b, got);
    EXPECT_EQ(got, (std::vector<std::uint32_t>{0, 1}));
}

TEST(CulledLists, PaddingIsLeftOutAndThreadsDoNotChangeTheLists) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<CullSphere> spheres;
    for (int i = 0; i < 500; ++i)
        spheres.push_back(sphere(20 * u(rng), 0, 20 * u(rng), 0.5f + u(rng)));
    LightGrid grid(spheres);
    const size_t lanes = 16, count = 1000, items = 64;  // 1024 points, the last 24 padding
    std::vector<float> px(items * lanes, 0.0f), py(items * lanes, 0.0f), pz(items * lanes, 0.0f);
    for (size_t i = 0; i < count; ++i) {
        px[i] = 10 + 0.01f * float(i % 100);  // a row of points near (10, 0, 10 + …)
        pz[i] = 10 + 0.01f * float(i / 100);
    }
    CulledLists one, many, narrow;
    build_culled_lists(grid, px.data(), py.data(), pz.data(), count, lanes, items, one, 1);
    build_culled_lists(grid, px.data(), py.data(), pz.data(), count, lanes, items, many, 7);
    EXPECT_EQ(one.index, many.index);
    EXPECT_EQ(one.ranges, many.ranges);
    EXPECT_EQ(one.visits, many.visits);
    // The filter's SSE2 version (CPUs without AVX2) gives the same lists as the default.
    const bool was = use_avx2_cull_filter(false);
    build_culled_lists(grid, px.data(), py.data(), pz.data(), count, lanes, items, narrow, 2);
    use_avx2_cull_filter(was);
    EXPECT_EQ(one.index, narrow.index);
    EXPECT_EQ(one.ranges, narrow.ranges);
    // Grouping work-items by a key (the host's image rows) changes how the grid is queried, not
    // the lists.
    std::vector<std::uint32_t> key(items);
    for (size_t g = 0; g < items; ++g) key[g] = std::uint32_t(g / 5);
    CulledLists keyed;
    build_culled_lists(grid, px.data(), py.data(), pz.data(), count, lanes, items, keyed, 2,
                       key.data());
    EXPECT_EQ(one.index, keyed.index);
    EXPECT_EQ(one.ranges, keyed.ranges);
    // Work-item 62 holds points 992..999 and 8 padding points at the origin, which must not pull
    // its box (and lights near the origin) in; work-item 63 is all padding: an empty list.
    EXPECT_EQ(one.ranges[2 * 63 + 1], 0u);
    for (std::uint32_t k = 0; k < one.ranges[2 * 62 + 1]; ++k) {
        const CullSphere& s = spheres[grid.order()[one.index[one.ranges[2 * 62] + k]]];
        EXPECT_LT(std::abs(s.x - 10.5f) + std::abs(s.z - 10.1f), 4.0f);
    }
    // Each list is exactly the positions of the spheres that meet its work-item's box, in
    // increasing order.
    std::vector<std::uint32_t> position(spheres.size());
    for (size_t k = 0; k < grid.order().size(); ++k) position[grid.order()[k]] = std::uint32_t(k);
    std::uint64_t visits = 0;
    for (size_t g = 0; g < items; ++g) {
        const size_t p0 = g * lanes, p1 = std::min(count, p0 + lanes);
        std::vector<std::uint32_t> want;
        if (p0 < p1) {
            float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
            for (size_t p = p0; p < p1; ++p) {
                const float v[3] = {px[p], py[p], pz[p]};
                for (int a = 0; a < 3; ++a) {
                    lo[a] = std::min(lo[a], v[a]);
                    hi[a] = std::max(hi[a], v[a]);
                }
            }
            for (size_t i = 0; i < spheres.size(); ++i)
                if (sphere_meets_box(spheres[i], lo, hi)) want.push_back(position[i]);
            std::sort(want.begin(), want.end());
            visits += want.size() * (p1 - p0);
        }
        const std::vector<std::uint32_t> got(
            one.index.begin() + one.ranges[2 * g],
            one.index.begin() + one.ranges[2 * g] + one.ranges[2 * g + 1]);
        EXPECT_EQ(got, want) << "work-item " << g;
    }
    EXPECT_EQ(one.visits, visits);
}

// --- whole frames: culled against brute force and the reference --------------------------------

// The test shader, culling whenever some light is bounded (the default waits for
// kDefaultCullMinRecords point and spot records: below that brute force is cheaper), on the
// G-buffer path (EveryLayoutAndBandSizeGivesTheBruteForceBits and the examples' test also run
// the frame kernel's): the two paths' resolves agree to rounding only (kernel_frame_path_test),
// so brute force on the same path is what culling must match bit for bit.
KernelShader& culling_shader() {
    static KernelShader shader = [] {
        ShaderLayout layout;
        layout.cull_min_records = 1;
        layout.fused = false;
        return KernelShader(testing::test_runtime(), layout);
    }();
    return shader;
}

// A floor, spheres and a box under many ranged point and spot lights, with a few lights that are
// never culled (unranged, directional), lights behind the camera that reach what it sees, lights
// of intensity 0 and lights that reach nothing visible.
Scene many_light_scene(unsigned seed, int lights, SpecularModel model) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_grid(s, 24, 24, {-6, 0, -6}, {12, 0, 0}, {0, 0, 12});
    for (int i = 0; i < 5; ++i)
        meshes::add_uv_sphere(s, 800,
                              glm::translate(glm::mat4(1), {-4 + 2.0f * i, 0.6f, -1 + u(rng)}) *
                                  glm::scale(glm::mat4(1), glm::vec3(0.6f)));
    meshes::add_cube(
        s, glm::translate(glm::mat4(1), {0, 0.5f, 2}) * glm::scale(glm::mat4(1), glm::vec3(0.5f)));
    Material m;
    m.Kd = {0.7f, 0.6f, 0.5f};
    m.Ks = {0.3f, 0.3f, 0.3f};
    m.Ns = 40;
    s.materials.push_back(m);
    for (Triangle& t : s.triangles) t.material = 1;
    for (int i = 0; i < lights; ++i) {
        const glm::vec3 p = {12 * u(rng) - 6, 0.05f + 1.5f * u(rng), 12 * u(rng) - 6};
        const glm::vec3 intensity = glm::vec3(0.5f + u(rng), 0.5f + u(rng), 0.5f + u(rng));
        if (i % 3 != 2) {
            PointLight l;
            l.position = p;
            l.intensity = i % 50 == 7 ? glm::vec3(0) : intensity;
            l.range = 0.3f + 1.2f * u(rng);
            s.lights.push_back(l);
        } else {
            SpotLight l;
            l.position = p;
            l.intensity = 3.0f * intensity;
            l.direction = glm::normalize(glm::vec3(u(rng) - 0.5f, -1, u(rng) - 0.5f));
            l.total_width_deg = 5 + 80 * u(rng);
            l.falloff_start_deg = l.total_width_deg * (0.3f + 0.7f * u(rng));
            l.range = 0.5f + 2.0f * u(rng);
            s.lights.push_back(l);
        }
    }
    PointLight unranged;
    unranged.position = {0, 4, 0};
    unranged.intensity = glm::vec3(2);
    s.lights.push_back(unranged);
    DirectionalLight sun;
    sun.direction = {-1, -2, -0.5f};
    sun.radiance = glm::vec3(0.05f);
    s.lights.push_back(sun);
    s.ambient = glm::vec3(0.02f);
    s.specular = model;
    meshes::update_bounds(s);
    s.camera.position = {0, 2.5f, 5.5f};
    s.camera.look_at = {0, 0, -1};
    s.camera.fov_y_deg = 50;
    s.camera.width = 200;
    s.camera.height = 120;
    // Behind the camera (behind its image plane), reaching the floor in view: culled like the
    // rest.
    for (int i = 0; i < 4; ++i) {
        PointLight l;
        l.position = {-1.5f + i, 2.5f, 6.5f};
        l.intensity = glm::vec3(8);
        l.range = 5;
        s.lights.push_back(l);
    }
    return s;
}

struct Frame {
    ShadedImage image;
    FrameStats stats;
};

Frame shade_with(KernelShader& shader, const Scene& s, const VisibilityBuffer& vis,
                 bool aov = false) {
    DeviceScene device(shader.runtime(), s);
    ImageAccumulator acc(vis.width, vis.height, aov);
    Frame f;
    f.stats = shader.shade_frame(s, device, device.lights, vis, aov, acc);
    f.image = std::move(acc.image);
    return f;
}

TEST(LightCulling, CulledFrameIsBitIdenticalToBruteForceAndMatchesTheReference) {
    for (SpecularModel model : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
        Scene s = many_light_scene(3, 600, model);
        const VisibilityBuffer vis = rasterize(s);
        const Frame culled = shade_with(culling_shader(), s, vis);
        s.light_culling = LightCulling::Off;
        const Frame brute = shade_with(culling_shader(), s, vis);
        ASSERT_TRUE(culled.stats.culled);
        ASSERT_FALSE(brute.stats.culled);
        EXPECT_EQ(culled.image.rgb, brute.image.rgb);
        // The lists are short: most lights are dropped at most points (600 point and spot lights
        // plus 5 that reach everywhere or behind the camera).
        EXPECT_LT(culled.stats.lights_per_point(), 0.2 * brute.stats.lights_per_point());
        EXPECT_GT(culled.stats.lights_per_point(), 1.0);
        const reference::Image r = reference::shade(s, vis);
        const ValidationMetrics m = compare_images(culled.image, r, 1e-3);
        ASSERT_GT(m.covered, m.pixels / 3);
        EXPECT_TRUE(m.pass) << "max rel " << m.max_rel_err << " at [" << m.worst_x << ", "
                            << m.worst_y << "]";
    }
}

// The GPU layout (one point a work-item), narrower vectors, no doubles and bands of a few rows:
// the lists follow the work-items whatever their width, and the bits stay those of brute force
// (which the reference checks in KernelVsReference.* for every layout).
TEST(LightCulling, EveryLayoutAndBandSizeGivesTheBruteForceBits) {
    Scene s = many_light_scene(8, 300, SpecularModel::BlinnPhong);
    const VisibilityBuffer vis = rasterize(s);
    // Both paths: the G-buffer one, and the frame kernel's (a resolve-only pass for the lists'
    // P, then the culled frame kernel), each against brute force on the same path.
    for (bool fused : {false, true})
        for (int lanes : {1, 4, 16}) {
            ShaderLayout layout;
            layout.lanes = lanes;
            layout.local = lanes == 1 ? 64 : 4;
            layout.fp64 = lanes != 4;
            layout.band_pixels = 200 * 7;  // 7-row bands
            layout.fused = fused;
            KernelShader shader(testing::test_runtime(), layout);
            s.light_culling = LightCulling::Clustered;
            const Frame culled = shade_with(shader, s, vis);
            s.light_culling = LightCulling::Off;
            const Frame brute = shade_with(shader, s, vis);
            ASSERT_TRUE(culled.stats.culled);
            EXPECT_EQ(culled.image.rgb, brute.image.rgb) << "lanes " << lanes << " fused " << fused;
            EXPECT_LT(culled.stats.lights_per_point(), 0.5 * brute.stats.lights_per_point());
        }
}

// Shadowed lights in culled lists (issue 13 item 2): a record's shadow slot travels with it into
// every list, so a culled frame with shadow maps is the brute-force frame's bits, and both agree
// with the reference's own lookup of the same maps.
TEST(LightCulling, ShadowedLightsKeepTheirMapsInTheLists) {
    Scene s = many_light_scene(11, 150, SpecularModel::BlinnPhong);
    ShadowSettings st;
    st.enabled = true;
    st.resolution = 256;
    // Beside and above the spheres (x = −4 … 4, y = 0.6, radius 0.6): their shadows fall on the
    // floor within the lights' ranges.
    for (int i = 0; i < 3; ++i) {
        PointLight p;
        p.position = {-3.1f + 4.0f * float(i), 1.3f, -0.2f};
        p.intensity = glm::vec3(2.0f);
        p.range = 3.0f;
        p.shadow = st;
        s.lights.push_back(p);
        SpotLight sp;
        sp.position = {-2.6f + 4.0f * float(i), 2.4f, 0.3f};
        sp.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.5f));
        sp.intensity = glm::vec3(6.0f);
        sp.total_width_deg = 35;
        sp.falloff_start_deg = 25;
        sp.range = 4.0f;
        sp.shadow = st;
        s.lights.push_back(sp);
    }
    const VisibilityBuffer vis = rasterize(s);
    const ShadowMaps maps = build_shadow_maps(s);
    KernelShader& shader = culling_shader();
    const DeviceLights with_maps = upload_lights(shader.runtime(), pack_lights(s, &maps));
    DeviceScene device(shader.runtime(), s);
    auto frame = [&](const DeviceLights& lights) {
        ImageAccumulator acc(vis.width, vis.height, false);
        Frame f;
        f.stats = shader.shade_frame(s, device, lights, vis, false, acc);
        f.image = std::move(acc.image);
        return f;
    };
    const Frame culled = frame(with_maps);
    const Frame unshadowed = frame(device.lights);
    s.light_culling = LightCulling::Off;
    const Frame brute = frame(with_maps);
    ASSERT_TRUE(culled.stats.culled);
    ASSERT_FALSE(brute.stats.culled);
    EXPECT_EQ(culled.image.rgb, brute.image.rgb);
    EXPECT_NE(culled.image.rgb, unshadowed.image.rgb);  // the maps did shadow something
    reference::Shadowing look_up;
    look_up.mode = reference::Shadowing::Mode::Maps;
    look_up.maps = &maps;
    const ValidationMetrics m =
        compare_images(culled.image, reference::shade(s, vis, 0, look_up), 1e-3);
    EXPECT_TRUE(m.pass) << "max rel " << m.max_rel_err;
}

// Lights that the culler must not drop: behind the camera (their light falls on the floor in
// view), exactly at range from the floor. Without those lights the image must differ.
TEST(LightCulling, LightsBehindTheCameraStillLightWhatItSees) {
    Scene s = many_light_scene(4, 0, SpecularModel::BlinnPhong);  // only the extra lights
    const VisibilityBuffer vis = rasterize(s);
    const Frame culled = shade_with(culling_shader(), s, vis);
    Scene dark = s;
    dark.lights.resize(2);  // the unranged point light and the sun
    const Frame without = shade_with(culling_shader(), dark, vis);
    const CameraFrame cf = make_camera_frame(s.camera);
    for (size_t i = 2; i < s.lights.size(); ++i)
        ASSERT_LT(glm::dot(glm::dvec3(s.lights[i].as<PointLight>()->position) - cf.eye, cf.forward),
                  0.0);
    EXPECT_NE(culled.image.rgb, without.image.rgb);
    s.light_culling = LightCulling::Off;
    EXPECT_EQ(culled.image.rgb, shade_with(culling_shader(), s, vis).image.rgb);
}

// Range edge cases: a light of intensity 0 (in no list), ranges so small that they reach
// nothing, a range that ends exactly on the floor (window 0 there).
TEST(LightCulling, RangeEdgeCasesMatchBruteForce) {
    Scene s = many_light_scene(6, 0, SpecularModel::BlinnPhong);
    s.lights.clear();
    PointLight zero;
    zero.position = {0, 0.5f, 0};
    zero.intensity = glm::vec3(0);
    s.lights.push_back(zero);  // I = 0, no range: reaches nowhere
    PointLight tiny;
    tiny.position = {1, 0.5f, 0};
    tiny.intensity = glm::vec3(5);
    tiny.range = 1e-20f;
    s.lights.push_back(tiny);
    PointLight touching;  // 0.25 above the floor, range 0.25: its window ends on the floor
    touching.position = {-1, 0.25f, 1};
    touching.intensity = glm::vec3(5);
    touching.range = 0.25f;
    s.lights.push_back(touching);
    PointLight just_reaching = touching;
    just_reaching.position = {1, 0.25f, 1};
    just_reaching.range = 0.2501f;
    s.lights.push_back(just_reaching);
    SpotLight away;  // a narrow spot pointing up from the floor: its cone misses everything
    away.position = {0, 0.05f, 0.5f};
    away.direction = {0, 1, 0};
    away.intensity = glm::vec3(50);
    away.total_width_deg = away.falloff_start_deg = 10;
    away.range = 2;
    s.lights.push_back(away);
    const VisibilityBuffer vis = rasterize(s);
    const Frame culled = shade_with(culling_shader(), s, vis);
    ASSERT_TRUE(culled.stats.culled);
    s.light_culling = LightCulling::Off;
    const Frame brute = shade_with(culling_shader(), s, vis);
    EXPECT_EQ(culled.image.rgb, brute.image.rgb);
    EXPECT_TRUE(compare_images(culled.image, reference::shade(s, vis), 1e-3).pass);
    // The zero and tiny lights are in no list; the spot's bound sphere (up from the floor) meets
    // only the points near its apex.
    EXPECT_LT(culled.stats.lights_per_point(), 1.0);
}

// A scene without a bounded light is not culled at all (the existing examples: bit-identical).
TEST(LightCulling, SceneWithoutRangesTakesTheBrutePath) {
    Scene s = many_light_scene(2, 0, SpecularModel::BlinnPhong);
    s.lights.resize(2);
    const VisibilityBuffer vis = rasterize(s);
    EXPECT_FALSE(shade_with(culling_shader(), s, vis).stats.culled);
}

// A culled type's records sit on the device in its grid's order (what lets a query's result come
// out sorted), with or without culling; the others as packed.
TEST(LightCulling, TheDeviceHoldsACulledTypesRecordsInItsGridsOrder) {
    const Scene s = many_light_scene(4, 300, SpecularModel::BlinnPhong);
    const PackedLights packed = pack_lights(s);
    ClRuntime& rt = testing::test_runtime();
    const DeviceLights d = upload_lights(rt, packed);
    ASSERT_TRUE(d.grids[kLightType_point]);
    ASSERT_TRUE(d.grids[kLightType_spot]);
    ASSERT_FALSE(d.grids[kLightType_directional]);
    const std::vector<std::uint32_t>& order = d.grids[kLightType_point]->order();
    ASSERT_EQ(order.size(), packed.point.size());
    std::vector<ClsPointLight> on_device(packed.point.size());
    rt.queue().enqueueReadBuffer(d.point, CL_TRUE, 0, on_device.size() * sizeof(ClsPointLight),
                                 on_device.data());
    bool moved = false;
    for (size_t k = 0; k < order.size(); ++k) {
        EXPECT_EQ(std::memcmp(&on_device[k], &packed.point[order[k]], sizeof(ClsPointLight)), 0)
            << "position " << k;
        moved = moved || order[k] != k;
    }
    EXPECT_TRUE(moved) << "300 random lights kept their packed order";
    // The unranged point light (reaches everywhere) is first, the ones of intensity 0 last.
    EXPECT_EQ(order.front(), packed.point.size() - 5);
    EXPECT_EQ(d.grids[kLightType_point]->entry(order.size() - 1).rr, -1.0f);
}

// The many-light examples (scripts/make_many_lights.py) at small sizes: the reference loops over
// all 1,000 / 10,000 / 100,000 lights and agrees; culling and brute force give the same bits,
// AOVs included (the copies that fill a row's last work-item land on their own pixel).
TEST(LightCullingExamples, ValidateAndMatchBruteForce) {
    struct Case {
        const char* name;
        int width, height;
    };
    for (const Case c : {Case{"many_lights_1k", 96, 54}, Case{"many_lights_10k", 64, 36},
                         Case{"many_lights_100k", 32, 18}}) {
        Scene s = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/" + c.name + ".json",
                             {c.width, c.height});
        const VisibilityBuffer vis = rasterize(s);
        const Frame culled = shade_with(culling_shader(), s, vis, true);
        ASSERT_TRUE(culled.stats.culled) << c.name;
        const ValidationMetrics m = compare_images(culled.image, reference::shade(s, vis), 1e-3);
        EXPECT_TRUE(m.pass) << c.name << ": max rel " << m.max_rel_err;
        EXPECT_GT(m.covered, m.pixels / 3) << c.name;
        s.light_culling = LightCulling::Off;
        const Frame brute = shade_with(culling_shader(), s, vis, true);
        EXPECT_EQ(culled.image.rgb, brute.image.rgb) << c.name;
        EXPECT_EQ(culled.image.P, brute.image.P) << c.name;
        EXPECT_EQ(culled.image.primid, brute.image.primid) << c.name;
        EXPECT_LT(culled.stats.lights_per_point(), 0.2 * brute.stats.lights_per_point()) << c.name;
        // The default shader (the frame kernel, culling from kDefaultCullMinRecords lights): the
        // same bits as its own brute force.
        ASSERT_TRUE(testing::test_shader().fused());
        const Frame fused_brute = shade_with(testing::test_shader(), s, vis, true);
        s.light_culling = LightCulling::Clustered;
        const Frame fused_culled = shade_with(testing::test_shader(), s, vis, true);
        ASSERT_TRUE(fused_culled.stats.culled) << c.name;
        EXPECT_EQ(fused_culled.image.rgb, fused_brute.image.rgb) << c.name;
        EXPECT_EQ(fused_culled.image.P, fused_brute.image.P) << c.name;
    }
}

}  // namespace
}  // namespace clshade
