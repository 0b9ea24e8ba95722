// Area lights in scene files (SPEC §3.4): what is read, and every validation rule's error (one
// line naming the file and the key, exit 2 from the CLI).
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "loaders/scene_loader.h"
#include "tests/loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

constexpr const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

class AreaLoad : public ::testing::Test {
protected:
    void SetUp() override { dir_.write("tri.obj", kTriangle); }
    std::string scene(const std::string& light) {
        return dir_.write("s.json",
                          R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
                              "meshes": [{"obj": "tri.obj"}], "lights": [)" +
                              light + "]}");
    }
    AreaLight load(const std::string& light) {
        const Scene s = load_scene(scene(light));
        EXPECT_EQ(s.lights.size(), 1u);
        const AreaLight* a = s.lights.at(0).as<AreaLight>();
        EXPECT_NE(a, nullptr);
        return a ? *a : AreaLight{};
    }
    void expect_error(const std::string& light, const std::string& place, const std::string& what) {
        const std::string path = scene(light);
        const std::string msg = input_error_of([&] { load_scene(path); });
        EXPECT_THAT(msg, HasSubstr("s.json")) << light;
        EXPECT_THAT(msg, HasSubstr(place)) << light;
        EXPECT_THAT(msg, HasSubstr(what)) << light;
    }
    ScratchDir dir_;
};

TEST_F(AreaLoad, RectangleCornersNormalAndDefaults) {
    const AreaLight a = load(R"({"type": "area", "shape": "rectangle", "position": [0, 3, 0],
        "u": [0.5, 0, 0], "v": [0, 0, 0.25], "radiance": [4, 3, 2]})");
    ASSERT_EQ(a.vertices.size(), 4u);
    EXPECT_TRUE(a.rectangle);
    EXPECT_EQ(a.vertices[0], glm::vec3(-0.5f, 3, -0.25f));
    EXPECT_EQ(a.vertices[1], glm::vec3(0.5f, 3, -0.25f));
    EXPECT_EQ(a.vertices[2], glm::vec3(0.5f, 3, 0.25f));
    EXPECT_EQ(a.vertices[3], glm::vec3(-0.5f, 3, 0.25f));
    // n = normalize(u × v) = normalize((0, 0, 0.5) × ...) : (0.5,0,0) × (0,0,0.25) = (0, -0.125, 0)
    EXPECT_NEAR(a.normal.y, -1.0f, 1e-7f);
    EXPECT_NEAR(a.area(), 0.5, 1e-7);
    EXPECT_EQ(a.radiance, glm::vec3(4, 3, 2));
    EXPECT_FALSE(a.two_sided);
    EXPECT_TRUE(a.visible);
    EXPECT_EQ(a.method, "ltc");
    EXPECT_EQ(a.samples, 16);
}

TEST_F(AreaLoad, PolygonFacesTheSideItRunsCounterClockwiseFrom) {
    // SPEC's example: (0,3,0) → (1,3,0) → (0.5,3,1) is counter-clockwise seen from below (−y).
    const AreaLight a = load(R"({"type": "area", "shape": "polygon",
        "vertices": [[0, 3, 0], [1, 3, 0], [0.5, 3, 1]], "radiance": 2, "two_sided": true,
        "visible": false, "method": "sampled", "samples": 64})");
    EXPECT_FALSE(a.rectangle);
    ASSERT_EQ(a.vertices.size(), 3u);
    EXPECT_NEAR(a.normal.y, -1.0f, 1e-7f);
    EXPECT_NEAR(a.area(), 0.5, 1e-7);
    EXPECT_TRUE(a.two_sided);
    EXPECT_FALSE(a.visible);
    EXPECT_EQ(a.method, "sampled");
    EXPECT_EQ(a.samples, 64);
}

TEST_F(AreaLoad, ShadowsFalseIsAcceptedAndTrueIsAnError) {
    load(R"({"type": "area", "shape": "polygon", "vertices": [[0, 3, 0], [1, 3, 0], [0.5, 3, 1]],
        "radiance": 2, "shadows": false})");
    expect_error(R"({"type": "area", "shape": "polygon", "vertices": [[0, 3, 0], [1, 3, 0],
        [0.5, 3, 1]], "radiance": 2, "shadows": true})",
                 "lights[0].shadows", "area lights cast no shadows");
}

TEST_F(AreaLoad, EveryRuleNamesItsKey) {
    const std::string rect = R"("type": "area", "shape": "rectangle", "radiance": 1, )";
    const std::string poly = R"("type": "area", "shape": "polygon", "radiance": 1, )";
    expect_error(R"({"type": "area", "shape": "disc", "radiance": 1})", "lights[0].shape",
                 "unknown area light shape");
    expect_error(R"({"type": "area", "radiance": 1})", "lights[0]", "shape");
    expect_error("{" + rect + R"("position": [0, 1, 0], "u": [1, 0, 0], "v": [2, 0, 0]})",
                 "lights[0].v", "parallel to u");
    expect_error("{" + rect + R"("position": [0, 1, 0], "u": [0, 0, 0], "v": [0, 0, 1]})",
                 "lights[0].u", "zero vector");
    expect_error("{" + rect + R"("position": [0, 1, 0], "u": [1, 0, 0]})", "lights[0]", "v");
    expect_error("{" + rect + R"("position": [0, 1, 0], "u": [1, 0, 0], "v": [0, 0, 1],
                 "vertices": [[0, 0, 0]]})",
                 "lights[0].vertices", "unknown key");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0]]})", "lights[0].vertices",
                 "3 to 16 vertices, got 2");
    std::string many = "[";
    for (int i = 0; i < 17; ++i)
        many += (i ? "," : "") + std::string("[") + std::to_string(std::cos(i * 0.3696)) + ", 0, " +
                std::to_string(std::sin(i * 0.3696)) + "]";
    expect_error("{" + poly + R"("vertices": )" + many + "]}", "lights[0].vertices",
                 "3 to 16 vertices, got 17");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [2, 0, 0]]})",
                 "lights[0].vertices", "zero area");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0.01, 1]]})",
                 "lights[0].vertices[", "off the polygon's plane");
    // within 1e-4 × the diameter is planar enough
    load("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0.00005, 1]]})");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [2, 0, 0], [1, 0, 0.2], [1, 0, 2]]})",
                 "lights[0].vertices[2]", "not convex");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 1]]})",
                 "lights[0].vertices[1]", "parallel");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [1, 0, 0], [0, 0, 1]]})",
                 "lights[0].vertices", "repeats");
    // a pentagram: every turn is to the left, but it winds twice
    std::string star = "[";
    for (int i = 0; i < 5; ++i)
        star += (i ? "," : "") + std::string("[") + std::to_string(std::cos(i * 4 * M_PI / 5)) +
                ", 0, " + std::to_string(-std::sin(i * 4 * M_PI / 5)) + "]";
    expect_error("{" + poly + R"("vertices": )" + star + "]}", "lights[0].vertices", "winds");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "method": "mc"})",
                 "lights[0].method", "unknown area light method");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "samples": 0})",
                 "lights[0].samples", "");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "samples": 1e9})",
                 "lights[0].samples", "");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "radiance": -1})",
                 "lights[0].radiance", "");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, "x"], [0, 0, 1]]})",
                 "lights[0].vertices[1]", "");
    expect_error("{" + poly + R"("vertices": "square"})", "lights[0].vertices", "array");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "two_sided": 1})",
                 "lights[0].two_sided", "");
    expect_error("{" + poly + R"("vertices": [[0, 0, 0], [1, 0, 0], [0, 0, 1]], "radius": 1})",
                 "lights[0].radius", "unknown key");
}

}  // namespace
}  // namespace clshade

namespace clshade {
namespace {

TEST_F(AreaLoad, VisibleLightsAppendTheirEmittersAfterTheMeshes) {
    const Scene s =
        load_scene(scene(R"({"type": "area", "shape": "rectangle", "position": [0, 3, 0],
        "u": [0.5, 0, 0], "v": [0, 0, 0.25], "radiance": [4, 3, 2]},
        {"type": "area", "shape": "polygon", "vertices": [[0, 3, 0], [1, 3, 0], [0.5, 3, 1]],
         "radiance": 2, "two_sided": true},
        {"type": "area", "shape": "polygon", "vertices": [[0, 3, 0], [1, 3, 0], [0.5, 3, 1]],
         "radiance": 2, "visible": false})"));
    // the mesh's triangle first (its primid unchanged), then rectangle front and back (2 + 2),
    // the two-sided triangle once
    ASSERT_EQ(s.triangles.size(), 1u + 4u + 1u);
    EXPECT_EQ(s.triangles[0].material, 0u);
    const Material& front = s.materials[s.triangles[1].material];
    const Material& back = s.materials[s.triangles[3].material];
    EXPECT_EQ(front.Ke, glm::vec3(4, 3, 2));
    EXPECT_EQ(front.Kd, glm::vec3(0.0f));
    EXPECT_EQ(front.Ks, glm::vec3(0.0f));
    EXPECT_EQ(back.Ke, glm::vec3(0.0f));
    // the front is moved toward the emitting side (−y), the back away from it
    EXPECT_LT(s.positions[s.triangles[1].vertex[0]].y, 3.0f);
    EXPECT_GT(s.positions[s.triangles[3].vertex[0]].y, 3.0f);
    EXPECT_EQ(s.materials[s.triangles[5].material].Ke, glm::vec3(2.0f));
    EXPECT_EQ(s.positions[s.triangles[5].vertex[0]].y, 3.0f);
}

}  // namespace
}  // namespace clshade
