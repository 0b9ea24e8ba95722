// clshade — SPEC §3.7's scene keys: "light_culling" and "light_cutoff" (which gives ranges), and
// the bounds that light culling reads (loaders/lights/<type>.cpp).
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "loaders/scene_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";

std::string scene_json(const std::string& extra, const std::string& lights) {
    return R"({"camera": {"position": [0, 0, 3], "look_at": [0, 0, 0]},
               "meshes": [{"obj": "t.obj"}], )" +
           extra + R"("lights": [)" + lights + "]}";
}

Scene load(const ScratchDir& dir, const std::string& json) {
    dir.write("t.obj", kTriangleObj);
    return load_scene(dir.write("s.json", json));
}

TEST(LightCullingKeys, DefaultIsClusteredWithNoCutoff) {
    ScratchDir dir;
    Scene s =
        load(dir, scene_json("", R"({"type": "point", "position": [0, 1, 1], "intensity": 4})"));
    EXPECT_EQ(s.light_culling, LightCulling::Clustered);
    EXPECT_EQ(s.light_cutoff, 0.0);
    EXPECT_EQ(s.lights[0].as<PointLight>()->range, 0.0f);
    EXPECT_TRUE(s.lights[0].bounds().infinite);
}

TEST(LightCullingKeys, OffAndClusteredAreRead) {
    ScratchDir dir;
    EXPECT_EQ(load(dir, scene_json(R"("light_culling": "off", )", "")).light_culling,
              LightCulling::Off);
    EXPECT_EQ(load(dir, scene_json(R"("light_culling": "clustered", )", "")).light_culling,
              LightCulling::Clustered);
}

TEST(LightCullingKeys, BadValuesNameTheKey) {
    ScratchDir dir;
    EXPECT_THAT(input_error_of([&] { load(dir, scene_json(R"("light_culling": "tiled", )", "")); }),
                HasSubstr("light_culling: expected \"clustered\" or \"off\""));
    EXPECT_THAT(input_error_of([&] { load(dir, scene_json(R"("light_culling": 1, )", "")); }),
                HasSubstr("light_culling"));
    EXPECT_THAT(input_error_of([&] { load(dir, scene_json(R"("light_cutoff": -0.5, )", "")); }),
                HasSubstr("light_cutoff: must be >= 0"));
    EXPECT_THAT(input_error_of([&] { load(dir, scene_json(R"("light_cutoff": "high", )", "")); }),
                HasSubstr("light_cutoff"));
    EXPECT_THAT(input_error_of([&] { load(dir, scene_json(R"("light_cutof": 0.1, )", "")); }),
                HasSubstr("light_cutof"));
}

TEST(LightCullingKeys, CutoffGivesUnrangedPointAndSpotLightsTheirRange) {
    ScratchDir dir;
    Scene s =
        load(dir, scene_json(R"("light_cutoff": 0.01, )",
                             R"({"type": "point", "position": [0, 1, 1], "intensity": [1, 4, 2]},
                                      {"type": "point", "position": [0, 1, 1], "intensity": 4, "range": 3},
                                      {"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0],
                                       "intensity": 9},
                                      {"type": "point", "position": [0, 1, 1], "intensity": 0},
                                      {"type": "directional", "direction": [0, -1, 0], "radiance": 1})"));
    EXPECT_DOUBLE_EQ(s.light_cutoff, 0.01);
    EXPECT_FLOAT_EQ(s.lights[0].as<PointLight>()->range, 20.0f);  // sqrt(4 / 0.01)
    EXPECT_FLOAT_EQ(s.lights[1].as<PointLight>()->range, 3.0f);   // its own range stays
    EXPECT_FLOAT_EQ(s.lights[2].as<SpotLight>()->range, 30.0f);   // sqrt(9 / 0.01)
    // Intensity 0: no range (it reaches nowhere anyway), and its bounds say so.
    EXPECT_EQ(s.lights[3].as<PointLight>()->range, 0.0f);
    EXPECT_TRUE(s.lights[3].bounds().none);
    EXPECT_FALSE(s.lights[0].bounds().infinite);
    EXPECT_DOUBLE_EQ(s.lights[0].bounds().radius, 20.0);
    EXPECT_TRUE(s.lights[4].bounds().infinite);
    SpotLight dark;
    dark.range = 2;
    EXPECT_TRUE(Light(dark).bounds().none);  // I = 0, range or not
}

TEST(LightCullingKeys, HugeCutoffGivesATinyRangeNotZero) {
    ScratchDir dir;
    Scene s =
        load(dir, scene_json(R"("light_cutoff": 1e30, )",
                             R"({"type": "point", "position": [0, 1, 1], "intensity": 1e-6})"));
    const float r = s.lights[0].as<PointLight>()->range;
    EXPECT_GT(r, 0.0f);
    EXPECT_NEAR(r, 1e-18f, 1e-22f);
}

// SPEC §3.2's window is 0 from d = range on; a spot light's bound must hold its whole cone.
TEST(LightBounds, SpotConeLiesInsideItsBoundingSphere) {
    for (float width : {1.0f, 20.0f, 44.9f, 45.0f, 60.0f, 89.0f, 90.0f, 120.0f, 179.0f}) {
        SpotLight l;
        l.position = {1, 2, 3};
        l.direction = glm::normalize(glm::vec3(0.3f, -1, 0.2f));
        l.intensity = glm::vec3(1);
        l.total_width_deg = width;
        l.falloff_start_deg = width;
        l.range = 5;
        const LightBounds b = l.bounds();
        ASSERT_FALSE(b.infinite);
        // Points on the cap's rim, the axis end and the apex: all inside (to rounding).
        const glm::dvec3 apex(l.position), axis(l.direction);
        const glm::dvec3 u = glm::normalize(glm::cross(axis, glm::dvec3(1, 0, 0)));
        const glm::dvec3 v = glm::cross(axis, u);
        const double t = width * M_PI / 180.0;
        for (int k = 0; k < 64; ++k) {
            const double a = 2 * M_PI * k / 64;
            for (double s : {0.25, 0.5, 1.0}) {
                const glm::dvec3 dir =
                    std::cos(t) * axis + std::sin(t) * (std::cos(a) * u + std::sin(a) * v);
                const glm::dvec3 p = apex + dir * (s * l.range);
                EXPECT_LE(glm::length(p - b.center), b.radius * (1 + 1e-9))
                    << "width " << width << ", angle " << a;
            }
        }
        EXPECT_LE(glm::length(apex - b.center), b.radius * (1 + 1e-9));
        EXPECT_LE(glm::length(apex + axis * double(l.range) - b.center), b.radius * (1 + 1e-9));
        // And it is the cone's bound, not just the range sphere, where the cone is narrow.
        if (width < 45) {
            EXPECT_LT(b.radius, 0.75 * l.range);
        }
    }
}

}  // namespace
}  // namespace clshade
