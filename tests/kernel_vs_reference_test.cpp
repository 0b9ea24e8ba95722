// The kernels against the independent double-precision reference on randomized scenes:
// random meshes, random mixes of all three light types (with and without range windows), random
// materials (illum 0/1/2, Ns log-uniform in [1, 1000]), both specular models. SPEC §6: every
// covered pixel and channel within rel 1e-3.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

glm::vec3 random_colour(std::mt19937& rng, float hi) {
    std::uniform_real_distribution<float> u(0.0f, hi);
    return {u(rng), u(rng), u(rng)};
}

glm::vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<float> n;
    glm::vec3 v;
    do v = {n(rng), n(rng), n(rng)};
    while (glm::length(v) < 1e-3f);
    return glm::normalize(v);
}

Scene random_scene(unsigned seed, SpecularModel model) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Scene s;
    meshes::ensure_default_material(s);
    // A sphere, a torus and a cube at random poses, and a floor grid.
    meshes::add_uv_sphere(
        s, 1500, glm::translate(glm::mat4(1), {-1.2f, 0.2f, 0}) * meshes::random_rotation(rng));
    meshes::add_torus(
        s, 1500, 0.8f, 0.3f,
        glm::translate(glm::mat4(1), {1.2f, 0.1f, 0.3f}) * meshes::random_rotation(rng));
    meshes::add_cube(s, glm::translate(glm::mat4(1), {0.1f, -0.2f, -1.3f}) *
                            meshes::random_rotation(rng) *
                            glm::scale(glm::mat4(1), glm::vec3(0.5f)));
    meshes::add_grid(s, 4, 4, {-2, -0.9f, -2}, {1, 0, 0}, {0, 0, 1});
    // Random materials; every triangle takes one of them.
    const int kMaterials = 8;
    for (int m = 0; m < kMaterials; ++m) {
        Material mat;
        mat.name = "random " + std::to_string(m);
        mat.Ka = random_colour(rng, 0.5f);
        mat.Kd = random_colour(rng, 0.9f);
        mat.Ks = random_colour(rng, 0.8f);
        mat.Ke = u(rng) < 0.2f ? random_colour(rng, 0.3f) : glm::vec3(0.0f);
        mat.Ns = std::exp(u(rng) * std::log(1000.0f));  // log-uniform in [1, 1000]
        float r = u(rng);
        mat.illum = r < 0.1f ? 0 : r < 0.25f ? 1 : r < 0.3f ? 5 : 2;  // 5: shades as 2
        s.materials.push_back(mat);
    }
    std::uniform_int_distribution<int> pick(1, kMaterials);
    for (Triangle& t : s.triangles) t.material = static_cast<std::uint32_t>(pick(rng));

    const int lights = 3 + static_cast<int>(u(rng) * 10);
    for (int i = 0; i < lights; ++i) {
        const float kind = u(rng);
        const glm::vec3 position = random_unit(rng) * (2.0f + 3.0f * u(rng));
        const glm::vec3 intensity = random_colour(rng, 20.0f);
        if (kind < 0.4f) {
            PointLight l;
            l.position = position;
            l.intensity = intensity;
            if (u(rng) < 0.5f) l.range = 2.0f + 6.0f * u(rng);
            s.lights.push_back(l);
        } else if (kind < 0.75f) {
            SpotLight l;
            l.position = position;
            l.intensity = intensity;
            l.direction = glm::normalize(-l.position + random_unit(rng) * 0.5f);
            l.total_width_deg = 10.0f + 70.0f * u(rng);
            l.falloff_start_deg = l.total_width_deg * (0.2f + 0.8f * u(rng));
            if (u(rng) < 0.3f) l.range = 3.0f + 6.0f * u(rng);
            s.lights.push_back(l);
        } else {
            DirectionalLight l;
            l.direction = random_unit(rng);
            l.radiance = random_colour(rng, 1.5f);
            s.lights.push_back(l);
        }
    }
    s.ambient = random_colour(rng, 0.2f);
    s.background = random_colour(rng, 0.3f);
    s.specular = model;
    meshes::update_bounds(s);
    const float azimuth = 6.2831853f * u(rng);  // from above the floor, any side
    meshes::frame_camera(s, 160, 120, 35.0f + 30.0f * u(rng),
                         {std::cos(azimuth), 0.4f + 0.8f * u(rng), std::sin(azimuth)}, 1.0f);
    return s;
}

class KernelVsReference : public ::testing::TestWithParam<unsigned> {};

TEST_P(KernelVsReference, RandomSceneWithinRelTolerance) {
    for (SpecularModel model : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
        Scene s = random_scene(GetParam(), model);
        VisibilityBuffer vis = rasterize(s);
        ShadedImage k = testing::test_shader().shade(s, vis);
        reference::Image r = reference::shade(s, vis);
        ValidationMetrics m = compare_images(k, r, 1e-3);
        if (const char* dir = std::getenv("CLSHADE_TEST_DUMP")) {  // look at the scenes
            ReportInputs in;
            in.kernel = &k;
            in.reference = &r;
            in.metrics = &m;
            in.scene = &s;
            in.vis = &vis;
            write_report(std::string(dir) + "/seed" + std::to_string(GetParam()), in);
        }
        ASSERT_GT(m.covered, m.pixels / 10) << "the scene should cover the image";
        EXPECT_TRUE(m.pass) << "seed " << GetParam()
                            << (model == SpecularModel::Phong ? " phong" : " blinn") << ": max rel "
                            << m.max_rel_err << " at [" << m.worst_x << ", " << m.worst_y << "], "
                            << m.failing_pixels << " failing pixels";
        EXPECT_LE(m.max_rel_err, 1e-3);
    }
}

INSTANTIATE_TEST_SUITE_P(Seeds, KernelVsReference, ::testing::Range(1u, 13u));

// The layout a GPU gets (one lane a work-item, 64-item groups) and the narrower vector widths,
// run on PoCL: the same kernel source must be right whatever CLS_W the host picks.
// A negative lane count stands for 16 lanes without doubles: the path of a device without
// cl_khr_fp64, which decides the discontinuities in float.
class KernelLayoutVsReference : public ::testing::TestWithParam<int> {};

TEST_P(KernelLayoutVsReference, RandomScenesWithinRelTolerance) {
    ShaderLayout layout;
    layout.lanes = std::abs(GetParam());
    layout.local = layout.lanes == 1 ? 64 : 4;
    layout.fp64 = GetParam() > 0;
    KernelShader shader(testing::test_runtime(), layout);
    for (unsigned seed : {3u, 8u})
        for (SpecularModel model : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
            Scene s = random_scene(seed, model);
            VisibilityBuffer vis = rasterize(s);
            ValidationMetrics m =
                compare_images(shader.shade(s, vis), reference::shade(s, vis), 1e-3);
            EXPECT_TRUE(m.pass) << "lanes " << GetParam() << ", seed " << seed << ": max rel "
                                << m.max_rel_err << ", " << m.failing_pixels << " failing";
        }
}

INSTANTIATE_TEST_SUITE_P(Lanes, KernelLayoutVsReference, ::testing::Values(1, 4, 8, -16));

TEST(KernelVsReference, FullHdExampleHasNoTerminatorMismatch) {
    // At 1920×1080 the lecture's spheres put pixels within float rounding of N·vL = 0, where S
    // jumps; before the double-precision decisions one of them differed from the reference by
    // 5.5%. Every pixel must now agree.
    Scene s = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/lecture_spheres.json",
                         {1920, 1080});
    VisibilityBuffer vis = rasterize(s);
    ValidationMetrics m =
        compare_images(testing::test_shader().shade(s, vis), reference::shade(s, vis), 1e-3);
    EXPECT_TRUE(m.pass) << "max rel " << m.max_rel_err << " at [" << m.worst_x << ", " << m.worst_y
                        << "], " << m.failing_pixels << " failing pixels";
}

TEST(KernelVsReference, UncoveredPixelsShowTheBackground) {
    Scene s = random_scene(99, SpecularModel::BlinnPhong);
    VisibilityBuffer vis = rasterize(s);
    ShadedImage k = testing::test_shader().shade(s, vis);
    size_t uncovered = 0;
    for (size_t p = 0; p < vis.prim.size(); ++p) {
        EXPECT_EQ(k.covered[p] != 0, vis.prim[p] != VisibilityBuffer::kMiss);
        if (vis.prim[p] != VisibilityBuffer::kMiss) continue;
        ++uncovered;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(k.rgb[p * 3 + c], s.background[c]);
    }
    EXPECT_GT(uncovered, 0u);
}

TEST(KernelVsReference, ShadingIsBitIdenticalAcrossRuns) {
    Scene s = random_scene(7, SpecularModel::BlinnPhong);
    VisibilityBuffer vis = rasterize(s);
    ShadedImage a = testing::test_shader().shade(s, vis, true);
    ShadedImage b = testing::test_shader().shade(s, vis, true);
    EXPECT_EQ(a.rgb, b.rgb);
    EXPECT_EQ(a.N, b.N);
    EXPECT_EQ(a.primid, b.primid);
}

}  // namespace
}  // namespace clshade
