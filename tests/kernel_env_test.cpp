// clshade — environment lights on the kernel path (host/environment.h + the shade kernel's
// directional loop): SPEC §3.3 against closed forms, against the reference, the visible
// background, and the median-cut fast method.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "env_test_util.h"
#include "host/gpu/environment.h"
#include "host/gpu/lights.h"
#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "host/validate/approximations.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "loaders/environment.h"
#include "loaders/lights/median_cut.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace et = env_testing;
using testing::TempDir;

// A sphere of radius 1 seen by a 48×36 camera, lit by one environment light.
Scene sphere_scene(const TempDir& dir, const std::string& mtl, const std::string& env_keys, int W,
                   int H, const std::vector<float>& rgb, const std::string& top = "") {
    et::write_image(dir.file("sky.exr"), W, H, rgb);
    dir.write("s.obj", et::sphere_obj(12, 24, 1.0));
    dir.write("s.mtl", "newmtl m\n" + mtl);
    return load_scene(
        dir.write("s.json", R"({"camera": {"position": [0.3, 0.8, 3], "look_at": [0, 0, 0],
      "fov_y_deg": 45, "width": 48, "height": 36}, "meshes": [{"obj": "s.obj"}], )" +
                                top + R"(
      "lights": [{"type": "environment", "image": "sky.exr")" +
                                env_keys + "}]}"));
}

TEST(KernelEnvironment, UniformRadianceOneGivesKdTimesTheCosineSumAndPi) {
    TempDir dir;
    const int W = 32, H = 16;
    const Scene scene = sphere_scene(dir, "Ka 0 0 0\nKd 0.6 0.4 0.2\nKs 0 0 0\n", "", W, H,
                                     et::uniform(W, H, 1.0f));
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
        const Scene scene =
            sphere_scene(dir, "Ka 0.1 0.1 0.1\nKd 0.5 0.3 0.2\nKs 0.4 0.4 0.4\nNs 40\n",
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
    for (size_t t = 0; t < 16 * 4; ++t)
        rgb[t * 3] = rgb[t * 3 + 1] = rgb[t * 3 + 2] = 0.0f;  // top half dark
    const Scene scene = sphere_scene(dir, "Kd 0.5 0.5 0.5\n", "", 16, 8, rgb);
    EXPECT_EQ(pack_lights(scene).directional.size(), 16u * 4);
}

// What a camera ray that meets no geometry shows of a visible environment (docs/environment.md),
// restated for the check below from SPEC §1's pinhole camera and the map's own texels: scale · the
// map bilinearly interpolated at the ray's direction d, θ = acos(d.y), φ = atan2(d.x, −d.z),
// u = (φ − rotation)/2π + 0.5, v = θ/π, texel centres at ((i+0.5)/W, (j+0.5)/H), columns wrap,
// rows clamp.
glm::dvec3 visible_environment(const Camera& cam, int x, int y, const std::vector<float>& map,
                               int W, int H, double scale, double rotation_deg) {
    const glm::dvec3 eye(cam.position), forward = glm::normalize(glm::dvec3(cam.look_at) - eye);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(cam.up)));
    const glm::dvec3 up = glm::cross(right, forward);
    const double ty = std::tan(glm::radians(double(cam.fov_y_deg)) / 2);
    const double tx = ty * cam.width / cam.height;
    const glm::dvec3 d = glm::normalize(forward + ((x + 0.5) / cam.width * 2 - 1) * tx * right +
                                        (1 - (y + 0.5) / cam.height * 2) * ty * up);
    double u = (std::atan2(d.x, -d.z) - glm::radians(rotation_deg)) / (2 * kPi) + 0.5;
    u -= std::floor(u);
    const double tu = u * W - 0.5, tv = std::acos(std::clamp(d.y, -1.0, 1.0)) / kPi * H - 0.5;
    const int i0 = static_cast<int>(std::floor(tu)), j0 = static_cast<int>(std::floor(tv));
    const double a = tu - i0, b = tv - j0;
    auto texel = [&](int i, int j) {
        i = ((i % W) + W) % W;
        j = std::clamp(j, 0, H - 1);
        const float* t = &map[(static_cast<size_t>(j) * W + i) * 3];
        return glm::dvec3(t[0], t[1], t[2]);
    };
    return scale * ((1 - b) * ((1 - a) * texel(i0, j0) + a * texel(i0 + 1, j0)) +
                    b * ((1 - a) * texel(i0, j0 + 1) + a * texel(i0 + 1, j0 + 1)));
}

TEST(KernelEnvironment, VisibleBackgroundMatchesTheReference) {
    TempDir dir;
    const Scene scene = sphere_scene(dir, "Kd 0.5 0.5 0.5\n",
                                     R"(, "visible": true, "scale": 2, "rotation_deg": 70)", 16, 8,
                                     et::varied(16, 8), R"("background": [0.9, 0, 0],)");
    const VisibilityBuffer vis = rasterize(scene);
    const ShadedImage k = testing::test_shader().shade(scene, vis);
    const reference::Image r = reference::shade(scene, vis, 2);
    size_t seen = 0;
    for (size_t p = 0; p < k.covered.size(); ++p) {
        if (k.covered[p]) continue;
        ++seen;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(k.rgb[p * 3 + c], r.rgb[p * 3 + c], 1e-5 * (1 + r.rgb[p * 3 + c]));
        // Not merely "not the background colour": the map's own value there, scale 2, rotated 70°.
        const int w = scene.camera.width;
        const glm::dvec3 want =
            visible_environment(scene.camera, static_cast<int>(p % w), static_cast<int>(p / w),
                                et::varied(16, 8), 16, 8, 2.0, 70.0);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(k.rgb[p * 3 + c], want[c], 1e-5 * (1 + want[c]))
                << "pixel " << p << " channel " << c;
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
        EXPECT_EQ(lights.size(),
                  static_cast<size_t>(K));  // no dark texel in et::varied: all K made
        double sum[3] = {0, 0, 0};
        for (const auto& l : lights) {
            for (int c = 0; c < 3; ++c) sum[c] += l.E[c];
            EXPECT_NEAR(std::hypot(l.direction[0], l.direction[1], l.direction[2]), 1.0, 1e-6);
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
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(one[0].direction[c], w[c], 1e-6);
    EXPECT_NEAR(one[0].E[2], 2.0 * et::d_omega(5, 64, 32), 1e-7);
    EXPECT_EQ(one[0].E[0], 0.0);
}

TEST(MedianCut, DiffuseShadingIsCloseToExactWithEnoughLights) {
    TempDir dir;
    const Scene exact = sphere_scene(dir, "Kd 0.6 0.6 0.6\n", "", 64, 32, et::varied(64, 32));
    Scene fast = exact;
    EnvironmentLight& env = *fast.lights[0].as<EnvironmentLight>();
    env.method = "median-cut";
    const VisibilityBuffer vis = rasterize(exact);
    const ShadedImage e = testing::test_shader().shade(exact, vis, true);
    double previous = INFINITY;
    for (int K : {16, 256}) {
        env.median_cut_lights = K;
        env.median_cut = std::make_shared<const std::vector<MedianCutLight>>(
            median_cut_lights(*env.map, glm::radians(double(env.rotation_deg)), env.scale, K));
        const ShadedImage f = testing::test_shader().shade(fast, vis);
        const nlohmann::json err = approximation_errors(f, e, e);
        const double mean = err["by_material"]["diffuse_dominated"]["mean_rel_err"].get<double>();
        EXPECT_LT(mean, previous) << "K " << K;  // more lights, less error
        previous = mean;
        EXPECT_EQ(err["pixels"], err["by_material"]["Ns<10"]["pixels"]);
    }
    EXPECT_LT(previous, 0.01);  // the documented target: mean ≤ 1% for diffuse materials
}

}  // namespace
}  // namespace clshade
