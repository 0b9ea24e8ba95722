// clshade — environment lights on the kernel path (host/environment.h + the shade kernel's
// directional loop): SPEC §3.3 against closed forms, against the reference, the visible
// background, and the median-cut fast method.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "env_test_util.h"
#include "host/gpu/environment.h"
#include "host/gpu/shader.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace et = env_testing;
using testing::TempDir;

// A sphere of radius 1 seen by a 48×36 camera, lit by one environment light.
Scene sphere_scene(const TempDir& dir, const std::string& mtl, const std::string& env_keys, int W, int H,
                   const std::vector<float>& rgb, const std::string& top = "") {
    et::write_image(dir.file("sky.exr"), W, H, rgb);
    dir.write("s.obj", et::sphere_obj(12, 24, 1.0));
    dir.write("s.mtl", "newmtl m\n" + mtl);
    return load_scene(dir.write("s.json", R"({"camera": {"position": [0.3, 0.8, 3], "look_at": [0, 0, 0],
      "fov_y_deg": 45, "width": 48, "height": 36}, "meshes": [{"obj": "s.obj"}], )" + top + R"(
      "lights": [{"type": "environment", "image": "sky.exr")" + env_keys + "}]}"));
}

TEST(KernelEnvironment, UniformRadianceOneGivesKdTimesTheCosineSumAndPi) {
    TempDir dir;
    const int W = 32, H = 16;
    const Scene scene = sphere_scene(dir, "Ka 0 0 0\nKd 0.6 0.4 0.2\nKs 0 0 0\n", "", W, H, et::uniform(W, H, 1.0f));
    const VisibilityBuffer vis = rasterize(scene);
    const ShadedImage img = testing::test_shader().shade(scene, vis, true);
    const glm::dvec3 Kd(0.6, 0.4, 0.2);
    size_t checked = 0;
    for (size_t p = 0; p < img.covered.size(); ++p) {
        if (!img.covered[p]) continue;
        const glm::dvec3 N(img.N[p * 3], img.N[p * 3 + 1], img.N[p * 3 + 2]);
        const double sum = et::cosine_sum(glm::normalize(N), W, H);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(img.rgb[p * 3 + c], Kd[c] * sum, 2e-5 * Kd[c] * sum) << "pixel " << p;
            // π up to the 32×16 midpoint sum's discretisation (< 1.2% here).
            EXPECT_NEAR(img.rgb[p * 3 + c], Kd[c] * kPi, 0.012 * Kd[c] * kPi) << "pixel " << p;
        }
        ++checked;
    }
    EXPECT_GT(checked, 300u);
}

TEST(KernelEnvironment, MatchesTheReferenceOnAVariedMapForBothSpecularModels) {
    for (const char* model : {"blinn-phong", "phong"}) {
        TempDir dir;
        const Scene scene = sphere_scene(dir, "Ka 0.1 0.1 0.1\nKd 0.5 0.3 0.2\nKs 0.4 0.4 0.4\nNs 40\n",
                                         R"(, "scale": 0.7, "rotation_deg": 35)", 32, 16, et::varied(32, 16),
                                         std::string(R"("ambient": 0.1, "specular": ")") + model + "\",");
        const VisibilityBuffer vis = rasterize(scene);
        const ShadedImage k = testing::test_shader().shade(scene, vis);
        const reference::Image r = reference::shade(scene, vis, 2);
        const ValidationMetrics m = compare_images(k, r, 1e-3);
        EXPECT_TRUE(m.pass) << model << ": max rel " << m.max_rel_err;
        EXPECT_GT(m.covered, 300u);
    }
}

TEST(KernelEnvironment, ZeroTexelsAreSkippedAndTheRestBecomeOneLightEach) {
    TempDir dir;
    std::vector<float> rgb = et::varied(16, 8);
    for (size_t t = 0; t < 16 * 4; ++t) rgb[t * 3] = rgb[t * 3 + 1] = rgb[t * 3 + 2] = 0.0f;  // top half dark
    const Scene scene = sphere_scene(dir, "Kd 0.5 0.5 0.5\n", "", 16, 8, rgb);
    EXPECT_EQ(pack_lights(scene).directionals.size(), 16u * 4);
}

TEST(KernelEnvironment, VisibleBackgroundMatchesTheReference) {
    TempDir dir;
    const Scene scene = sphere_scene(dir, "Kd 0.5 0.5 0.5\n", R"(, "visible": true, "scale": 2, "rotation_deg": 70)",
                                     16, 8, et::varied(16, 8), R"("background": [0.9, 0, 0],)");
    const VisibilityBuffer vis = rasterize(scene);
    const ShadedImage k = testing::test_shader().shade(scene, vis);
    const reference::Image r = reference::shade(scene, vis, 2);
    size_t seen = 0;
    for (size_t p = 0; p < k.covered.size(); ++p) {
        if (k.covered[p]) continue;
        ++seen;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(k.rgb[p * 3 + c], r.rgb[p * 3 + c], 1e-5 * (1 + r.rgb[p * 3 + c]));
        EXPECT_NE(k.rgb[p * 3 + 1], 0.0f);  // not the background colour
    }
    EXPECT_GT(seen, 500u);
}

TEST(MedianCut, KeepsKLightsCarryingTheMapsPowerLessItsCosineSpread) {
    EnvironmentMap m;
    m.width = 64, m.height = 32;
    m.rgb = et::varied(64, 32);
    double power[3];
    environment_power(m, power);
    double previous = 0;
    for (int K : {1, 7, 64, 256}) {
        const auto lights = median_cut_lights(m, 0.3, 1.5, K);
        EXPECT_EQ(lights.size(), static_cast<size_t>(K));  // no dark texel in et::varied: all K made
        double sum[3] = {0, 0, 0};
        for (const auto& l : lights) {
            for (int c = 0; c < 3; ++c) sum[c] += l.radiance.s[c];
            EXPECT_NEAR(std::hypot(l.to_light.s[0], l.to_light.s[1], l.to_light.s[2]), 1.0, 1e-6);
        }
        // Each light carries its region's power times the region's concentration |M|/P <= 1:
        // smaller regions, more of the power.
        EXPECT_LE(sum[1], 1.5 * power[1] * (1 + 1e-6)) << "K " << K;
        EXPECT_GT(sum[1], previous) << "K " << K;
        previous = sum[1];
    }
    EXPECT_GT(previous, 0.97 * 1.5 * power[1]);
    // One bright texel alone: its light is exactly the texel (direction ω, E = scale·L·Δω).
    m.rgb.assign(m.rgb.size(), 0.0f);
    m.rgb[(5 * 64 + 40) * 3 + 2] = 2.0f;
    const auto one = median_cut_lights(m, 0.0, 1.0, 16);
    ASSERT_EQ(one.size(), 1u);
    const glm::dvec3 w = et::omega(40, 5, 64, 32, 0.0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(one[0].to_light.s[c], w[c], 1e-6);
    EXPECT_NEAR(one[0].radiance.s[2], 2.0 * et::d_omega(5, 64, 32), 1e-7);
    EXPECT_EQ(one[0].radiance.s[0], 0.0f);
}

TEST(MedianCut, DiffuseShadingIsCloseToExactWithEnoughLights) {
    TempDir dir;
    const Scene exact = sphere_scene(dir, "Kd 0.6 0.6 0.6\n", "", 64, 32, et::varied(64, 32));
    Scene fast = exact;
    fast.lights[0].method = "median-cut";
    const VisibilityBuffer vis = rasterize(exact);
    const ShadedImage e = testing::test_shader().shade(exact, vis, true);
    double previous = INFINITY;
    for (int K : {16, 256}) {
        fast.lights[0].median_cut_lights = K;
        const ShadedImage f = testing::test_shader().shade(fast, vis);
        const nlohmann::json err = fast_vs_exact_errors(f, e);
        const double mean = err["diffuse_dominated"]["mean_rel_err"].get<double>();
        EXPECT_LT(mean, previous) << "K " << K;  // more lights, less error
        previous = mean;
        EXPECT_EQ(err["all"]["pixels"], err["Ns<10"]["pixels"]);
    }
    EXPECT_LT(previous, 0.01);  // the documented target: mean ≤ 1% for diffuse materials
}

}  // namespace
}  // namespace clshade
