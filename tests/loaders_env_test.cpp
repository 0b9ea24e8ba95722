// clshade — environment-map loading (loaders/environment.h): decoding, texel checks, the
// power-preserving reduction and every bad input, through the scene loader.
#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/errors.h"
#include "env_test_util.h"
#include "loaders/environment.h"
#include "loaders/scene_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;
namespace et = env_testing;

constexpr const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// The light's environment map; null for the other light types.
const EnvironmentMap* env_map(const Light& l) {
    const EnvironmentLight* e = l.as<EnvironmentLight>();
    return e ? e->map.get() : nullptr;
}

// A scene with one environment light whose extra keys are `extra` (e.g. `"resolution": [4, 2]`).
std::string scene_with_env(const ScratchDir& dir, const std::string& image,
                           const std::string& extra = "") {
    dir.write("tri.obj", kTri);
    return dir.write("s.json", R"({"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]},
      "meshes": [{"obj": "tri.obj"}],
      "lights": [{"type": "environment", "image": ")" +
                                   image + "\"" + (extra.empty() ? "" : ", " + extra) + "}]}");
}

TEST(EnvironmentLoader, FloatExrTexelsAreLinearAndInRowOrder) {
    ScratchDir dir;
    std::vector<float> rgb = et::varied(8, 4);
    et::write_image(dir.path("sky.exr"), 8, 4, rgb);
    const Scene s = load_scene(scene_with_env(dir, "sky.exr"));
    ASSERT_TRUE(env_map(s.lights[0]));
    const EnvironmentMap& m = *env_map(s.lights[0]);
    EXPECT_EQ(m.width, 8);
    EXPECT_EQ(m.height, 4);
    EXPECT_EQ(m.texel(5, 2)[1], rgb[(2 * 8 + 5) * 3 + 1]);
    EXPECT_EQ(m.texel(8 / 3, 1)[0], 400.0f);  // the sun of et::varied, row h/4
    EXPECT_TRUE(s.warnings.empty());
}

TEST(EnvironmentLoader, EightBitPngIsSrgbDecoded) {
    ScratchDir dir;
    std::vector<unsigned char> rgb8(4 * 2 * 3, 128);
    rgb8[0] = 255;
    et::write_image(dir.path("sky.png"), 4, 2, {}, rgb8);
    const Scene s = load_scene(scene_with_env(dir, "sky.png"));
    const EnvironmentMap& m = *env_map(s.lights[0]);
    const double v = 128.0 / 255.0, linear = std::pow((v + 0.055) / 1.055, 2.4);  // IEC 61966-2-1
    EXPECT_NEAR(m.texel(1, 1)[2], linear, 1e-6);
    EXPECT_NEAR(m.texel(0, 0)[0], 1.0, 1e-6);
}

TEST(EnvironmentReduction, KeepsTotalPowerPerChannel) {
    EnvironmentMap m;
    m.width = 64, m.height = 32;
    m.rgb = et::varied(64, 32);
    double before[3];
    environment_power(m, before);
    for (auto [W, H] : {std::pair{32, 16}, {13, 7}, {64, 1}, {1, 1}, {5, 32}}) {
        const EnvironmentMap r = reduce_environment(m, W, H);
        ASSERT_EQ(r.width, W);
        ASSERT_EQ(r.height, H);
        double after[3];
        environment_power(r, after);
        for (int c = 0; c < 3; ++c) {
            EXPECT_LE(std::abs(after[c] - before[c]), 0.005 * before[c])
                << W << "x" << H;  // the issue's 0.5%
            EXPECT_LE(std::abs(after[c] - before[c]), 1e-6 * before[c])
                << W << "x" << H;  // exact, to rounding
        }
    }
}

TEST(EnvironmentReduction, AveragesWhereTheSolidAngleIsTheSame) {
    // Halving only the columns keeps each row's Δω, so each target texel is the mean of two.
    EnvironmentMap m;
    m.width = 8, m.height = 4;
    m.rgb = et::varied(8, 4);
    const EnvironmentMap r = reduce_environment(m, 4, 4);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(r.texel(i, j)[c],
                            0.5 * (m.texel(2 * i, j)[c] + m.texel(2 * i + 1, j)[c]),
                            1e-5 * (1 + m.texel(2 * i, j)[c]));
    // A uniform map stays uniform up to the SPEC's own discretisation of Δω (a sin ratio).
    m.width = 64, m.height = 32;
    m.rgb = et::uniform(64, 32, 1.0f);
    const EnvironmentMap u = reduce_environment(m, 32, 16);
    for (float v : u.rgb) EXPECT_NEAR(v, 1.0, 3e-3);
}

TEST(EnvironmentLoader, ResolutionReducesTheMap) {
    ScratchDir dir;
    et::write_image(dir.path("sky.exr"), 16, 8, et::varied(16, 8));
    const Scene s = load_scene(scene_with_env(dir, "sky.exr", R"("resolution": [4, 2])"));
    const EnvironmentMap& m = *env_map(s.lights[0]);
    EXPECT_EQ(m.width, 4);
    EXPECT_EQ(m.height, 2);
    EXPECT_EQ(m.image_width, 16);
}

TEST(EnvironmentLoaderErrors, MissingImageNamesTheKeyAndPath) {
    ScratchDir dir;
    const std::string msg = input_error_of([&] { load_scene(scene_with_env(dir, "absent.exr")); });
    EXPECT_THAT(msg, HasSubstr("s.json: lights[0].image"));
    EXPECT_THAT(msg, HasSubstr(dir.path("absent.exr")));
}

TEST(EnvironmentLoaderErrors, UnreadableImageNamesTheKeyAndPath) {
    ScratchDir dir;
    dir.write("sky.exr", "this is not an EXR file");
    const std::string msg = input_error_of([&] { load_scene(scene_with_env(dir, "sky.exr")); });
    EXPECT_THAT(msg, HasSubstr("s.json: lights[0].image: cannot read the environment image"));
    EXPECT_THAT(msg, HasSubstr(dir.path("sky.exr")));
}

TEST(EnvironmentLoaderErrors, NanTexelIsNamed) {
    ScratchDir dir;
    std::vector<float> rgb = et::uniform(8, 4, 1.0f);
    rgb[(2 * 8 + 3) * 3 + 1] = std::nanf("");
    et::write_image(dir.path("sky.exr"), 8, 4, rgb);
    const std::string msg = input_error_of([&] { load_scene(scene_with_env(dir, "sky.exr")); });
    EXPECT_THAT(msg, HasSubstr("lights[0].image"));
    EXPECT_THAT(msg, HasSubstr("NaN value in channel G of texel (3, 2)"));
}

TEST(EnvironmentLoaderErrors, NegativeTexelIsNamed) {
    ScratchDir dir;
    std::vector<float> rgb = et::uniform(8, 4, 1.0f);
    rgb[(0 * 8 + 1) * 3 + 2] = -1.0f;
    et::write_image(dir.path("sky.exr"), 8, 4, rgb);
    const std::string msg = input_error_of([&] { load_scene(scene_with_env(dir, "sky.exr")); });
    EXPECT_THAT(msg, HasSubstr("negative value -1 in channel B of texel (1, 0)"));
}

TEST(EnvironmentLoader, CompressionRingingNegativesAreClampedWithAWarning) {
    ScratchDir dir;
    std::vector<float> rgb = et::uniform(8, 4, 1.0f);
    rgb[5 * 3] = -0.004f;  // like Blender's studio lights: well above −0.1 × mean
    et::write_image(dir.path("sky.exr"), 8, 4, rgb);
    const Scene s = load_scene(scene_with_env(dir, "sky.exr"));
    EXPECT_EQ(env_map(s.lights[0])->texel(5, 0)[0], 0.0f);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("1 slightly negative values"));
}

TEST(EnvironmentLoaderErrors, ResolutionLargerThanTheImage) {
    ScratchDir dir;
    et::write_image(dir.path("sky.exr"), 8, 4, et::uniform(8, 4, 1.0f));
    const std::string msg = input_error_of(
        [&] { load_scene(scene_with_env(dir, "sky.exr", R"("resolution": [16, 4])")); });
    EXPECT_THAT(msg, HasSubstr("s.json: lights[0].resolution: 16x4 is larger than the image"));
    EXPECT_THAT(input_error_of(
                    [&] { load_scene(scene_with_env(dir, "sky.exr", R"("resolution": [0, 2])")); }),
                HasSubstr("lights[0].resolution[0]"));
}

TEST(EnvironmentLoader, NotTwoToOneIsWarnedAndStillMapped) {
    ScratchDir dir;
    et::write_image(dir.path("sky.exr"), 6, 4, et::uniform(6, 4, 1.0f));
    const Scene s = load_scene(scene_with_env(dir, "sky.exr"));
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("lights[0].image"));
    EXPECT_THAT(s.warnings[0], HasSubstr("6x4, not 2:1"));
    EXPECT_EQ(env_map(s.lights[0])->width, 6);
}

TEST(EnvironmentLoaderErrors, UnknownMethodAndLightCount) {
    ScratchDir dir;
    et::write_image(dir.path("sky.exr"), 8, 4, et::uniform(8, 4, 1.0f));
    EXPECT_THAT(
        input_error_of([&] { load_scene(scene_with_env(dir, "sky.exr", R"("method": "sh9")")); }),
        HasSubstr("lights[0].method: expected \"exact\" or \"median-cut\""));
    EXPECT_THAT(input_error_of([&] {
                    load_scene(scene_with_env(dir, "sky.exr", R"("median_cut_lights": 0)"));
                }),
                HasSubstr("lights[0].median_cut_lights"));
}

}  // namespace
}  // namespace clshade
