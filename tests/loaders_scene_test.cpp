// clshade — scene JSON and bare-OBJ loading tests (SPEC §2).
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include "loaders/camera.h"
#include "loaders/scene_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

// A small valid latitude-longitude image (uniform radiance 1), so the scene loads whether or not
// the loader decodes environment images.
void write_latlong(const std::string& path, int w, int h) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3, 1.0f);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << path;
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
    out->close();
}

constexpr const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

TEST(SceneLoader, ReadsEveryFieldOfTheSpecExample) {
    ScratchDir dir;
    dir.write("scenes/models/tri.obj", kTriangleObj);
    write_latlong(dir.path("scenes/sky.exr"), 16, 8);
    const std::string path = dir.write("scenes/s.json", R"({
      "camera":   {"position": [0, 1, 4], "look_at": [0, 0.5, 0], "up": [0, 0, 1],
                   "fov_y_deg": 35, "width": 1280, "height": 720},
      "meshes":   [{"obj": "models/tri.obj", "translate": [1, 2, 3], "rotate_deg": [0, 0, 0], "scale": 2.0}],
      "ambient":  0.05,
      "background": [0.1, 0.2, 0.3],
      "specular": "phong",
      "lights": [
        {"type": "point",       "position": [2, 3, 2], "intensity": [20, 20, 20], "range": 8},
        {"type": "spot",        "position": [0, 4, 0], "direction": [0, -2, 0], "intensity": 40,
                                "total_width_deg": 30, "falloff_start_deg": 20},
        {"type": "directional", "direction": [-1, -1, -0.5], "radiance": [0.8, 0.8, 0.7]},
        {"type": "environment", "image": "sky.exr", "scale": 2.0, "rotation_deg": 90,
                                "resolution": [8, 4], "visible": true, "method": "exact"}
      ]
    })");
    const Scene s = load_scene(path);
    EXPECT_EQ(s.path, path);
    EXPECT_EQ(s.camera.position, glm::vec3(0, 1, 4));
    EXPECT_EQ(s.camera.look_at, glm::vec3(0, 0.5f, 0));
    EXPECT_EQ(s.camera.up, glm::vec3(0, 0, 1));
    EXPECT_EQ(s.camera.fov_y_deg, 35.0f);
    EXPECT_EQ(s.camera.width, 1280);
    EXPECT_EQ(s.camera.height, 720);
    EXPECT_EQ(s.mesh_count, 1);
    ASSERT_EQ(s.triangles.size(), 1u);
    EXPECT_EQ(s.positions[s.triangles[0].vertex[1]], glm::vec3(3, 2, 3));  // (1,0,0)*2 + (1,2,3)
    EXPECT_EQ(s.ambient, glm::vec3(0.05f));
    EXPECT_EQ(s.background, glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(s.specular, SpecularModel::Phong);
    ASSERT_EQ(s.lights.size(), 4u);
    EXPECT_TRUE(s.lights[0].is<PointLight>());
    const PointLight& point = std::get<PointLight>(s.lights[0].params);
    EXPECT_EQ(point.position, glm::vec3(2, 3, 2));
    EXPECT_EQ(point.intensity, glm::vec3(20));
    EXPECT_EQ(point.range, 8.0f);
    EXPECT_TRUE(s.lights[1].is<SpotLight>());
    const SpotLight& spot = std::get<SpotLight>(s.lights[1].params);
    EXPECT_EQ(spot.direction, glm::vec3(0, -1, 0));  // normalised
    EXPECT_EQ(spot.intensity, glm::vec3(40));
    EXPECT_EQ(spot.total_width_deg, 30.0f);
    EXPECT_EQ(spot.falloff_start_deg, 20.0f);
    EXPECT_EQ(spot.range, 0.0f);
    EXPECT_TRUE(s.lights[2].is<DirectionalLight>());
    const DirectionalLight& directional = std::get<DirectionalLight>(s.lights[2].params);
    expect_near(directional.direction, glm::normalize(glm::vec3(-1, -1, -0.5f)));
    EXPECT_EQ(directional.radiance, glm::vec3(0.8f, 0.8f, 0.7f));
    EXPECT_TRUE(s.lights[3].is<EnvironmentLight>());
    const EnvironmentLight& env = std::get<EnvironmentLight>(s.lights[3].params);
    EXPECT_EQ(env.image, dir.path("scenes/sky.exr"));
    EXPECT_EQ(env.scale, 2.0f);
    EXPECT_EQ(env.rotation_deg, 90.0f);
    EXPECT_EQ(env.env_width, 8);
    EXPECT_EQ(env.env_height, 4);
    EXPECT_TRUE(env.visible);
    EXPECT_EQ(env.method, "exact");
    EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(SceneLoader, OptionalKeysTakeTheirDocumentedDefaults) {
    ScratchDir dir;
    dir.write("tri.obj", kTriangleObj);
    write_latlong(dir.path("sky.exr"), 8, 4);
    const Scene s = load_scene(dir.write("s.json", R"({
      "camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
      "meshes": [{"obj": "tri.obj"}],
      "lights": [{"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "intensity": 1},
                 {"type": "environment", "image": "sky.exr"}]
    })"));
    EXPECT_EQ(s.camera.up, glm::vec3(0, 1, 0));
    EXPECT_EQ(s.camera.fov_y_deg, 40.0f);
    EXPECT_EQ(s.camera.width, 640);
    EXPECT_EQ(s.camera.height, 480);
    EXPECT_EQ(s.ambient, glm::vec3(0));
    EXPECT_EQ(s.background, glm::vec3(0));
    EXPECT_EQ(s.specular, SpecularModel::BlinnPhong);
    EXPECT_EQ(s.positions[s.triangles[0].vertex[1]], glm::vec3(1, 0, 0));
    const SpotLight& spot = std::get<SpotLight>(s.lights[0].params);
    EXPECT_EQ(spot.total_width_deg, 30.0f);
    EXPECT_EQ(spot.falloff_start_deg, 20.0f);
    const EnvironmentLight& env = std::get<EnvironmentLight>(s.lights[1].params);
    EXPECT_EQ(env.scale, 1.0f);
    EXPECT_EQ(env.rotation_deg, 0.0f);
    EXPECT_EQ(env.env_width, 0);
    EXPECT_FALSE(env.visible);
    EXPECT_EQ(env.method, "exact");
}

TEST(SceneLoader, MeshTransformIsScaleThenRotateXYZThenTranslate) {
    ScratchDir dir;
    dir.write("p.obj", "v 1 0 0\nv 0 1 0\nv 0 0 0\nf 1 2 3\n");
    auto vertex_after = [&](const std::string& mesh, int v) {
        const Scene s = load_scene(
            dir.write("s.json", R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
            "meshes": [)" + mesh + "]}"));
        return s.positions[s.triangles[0].vertex[v]];
    };
    // (1,0,0) scaled by 2, rotated 90 degrees about Z, translated by (1,0,0): (1, 2, 0).
    expect_near(
        vertex_after(
            R"({"obj": "p.obj", "scale": 2, "rotate_deg": [0, 0, 90], "translate": [1, 0, 0]})", 0),
        glm::vec3(1, 2, 0));
    // X before Y: (0,1,0) -> Rx90 -> (0,0,1) -> Ry90 -> (1,0,0). (Y first would give (0,0,1).)
    expect_near(vertex_after(R"({"obj": "p.obj", "rotate_deg": [90, 90, 0]})", 1),
                glm::vec3(1, 0, 0));
    // Y before Z: (1,0,0) -> Ry90 -> (0,0,-1) -> Rz90 -> (0,0,-1); Z first would give (0,1,0).
    expect_near(vertex_after(R"({"obj": "p.obj", "rotate_deg": [0, 90, 90]})", 0),
                glm::vec3(0, 0, -1));
    // Per-axis scale.
    expect_near(vertex_after(R"({"obj": "p.obj", "scale": [3, 4, 5]})", 1), glm::vec3(0, 4, 0));
}

TEST(SceneLoader, NonUniformScaleTransformsNormalsByTheInverseTranspose) {
    ScratchDir dir;
    dir.write("p.obj", "v 1 0 0\nv 0 1 0\nv 1 0 1\nvn 1 1 0\nf 1//1 2//1 3//1\n");
    const Scene s =
        load_scene(dir.write("s.json", R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
        "meshes": [{"obj": "p.obj", "scale": [4, 1, 1]}]})"));
    expect_near(s.normals[s.triangles[0].normal[0]], glm::normalize(glm::vec3(0.25f, 1, 0)));
}

TEST(SceneLoader, SeveralMeshesAreCountedAndWidthHeightOverridesApply) {
    ScratchDir dir;
    dir.write("tri.obj", kTriangleObj);
    const std::string path =
        dir.write("s.json", R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0],
        "width": 320, "height": 200}, "meshes": [{"obj": "tri.obj"}, {"obj": "tri.obj", "translate": [0, 0, 1]}],
        "lights": []})");
    const Scene s = load_scene(path, SceneLoadOptions{800, 0});
    EXPECT_EQ(s.mesh_count, 2);
    EXPECT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.camera.width, 800);
    EXPECT_EQ(s.camera.height, 200);
    EXPECT_EQ(s.bounds.max.z, 1.0f);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("no lights"));
}

// Every bbox corner projects inside the image, and the view comes from normalize(0, 0.35, 1).
void expect_frames(const Scene& s) {
    const CameraFrame f = make_camera_frame(s.camera);
    const glm::dvec3 lo(s.bounds.min), hi(s.bounds.max), centre = 0.5 * (lo + hi);
    expect_near(s.camera.look_at, glm::vec3(centre));
    const glm::dvec3 from = glm::normalize(glm::dvec3(s.camera.position) - centre);
    const glm::dvec3 want = glm::normalize(glm::dvec3(0, 0.35, 1));
    EXPECT_NEAR(glm::length(from - want), 0.0, 1e-5);
    EXPECT_EQ(s.camera.fov_y_deg, 40.0f);
    double largest = 0.0;
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 c((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        const glm::dvec3 d = c - f.eye;
        const double z = glm::dot(d, f.forward);
        ASSERT_GT(z, 0.0);
        const double x = glm::dot(d, f.right) / z / f.tan_half_x,
                     y = glm::dot(d, f.up) / z / f.tan_half_y;
        EXPECT_LT(std::abs(x), 1.0);
        EXPECT_LT(std::abs(y), 1.0);
        largest = std::max({largest, std::abs(x), std::abs(y)});
    }
    EXPECT_GT(largest, 0.5) << "the mesh should fill a good part of the frame";
}

TEST(BareObj, DefaultCameraFramesTheBoundingBoxAndALightRigIsAdded) {
    ScratchDir dir;
    const std::string obj = dir.write("wide.OBJ", "v -10 2 -1\nv 30 2 -1\nv -10 7 4\nf 1 2 3\n");
    const Scene s = load_scene(obj);
    EXPECT_EQ(s.path, obj);
    EXPECT_EQ(s.mesh_count, 1);
    EXPECT_EQ(s.camera.width, 640);
    EXPECT_EQ(s.camera.height, 480);
    expect_frames(s);
    ASSERT_GE(s.lights.size(), 2u);
    EXPECT_TRUE(s.lights[0].is<PointLight>());
    EXPECT_TRUE(s.lights[1].is<DirectionalLight>());
    EXPECT_EQ(s.ambient, glm::vec3(0.03f));
    // The key light sits up, right and in front of the centre, bright enough to light it
    // (irradiance I/d^2 at the centre of about 1).
    const glm::dvec3 centre = 0.5 * (glm::dvec3(s.bounds.min) + glm::dvec3(s.bounds.max));
    const PointLight& key = std::get<PointLight>(s.lights[0].params);
    const glm::dvec3 to_key = glm::dvec3(key.position) - centre;
    EXPECT_GT(to_key.x, 0.0);
    EXPECT_GT(to_key.y, 0.0);
    EXPECT_GT(to_key.z, 0.0);
    EXPECT_NEAR(key.intensity.x / glm::dot(to_key, to_key), 1.0, 1e-3);
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_THAT(s.warnings[0], HasSubstr("default camera"));
    EXPECT_THAT(s.warnings[1], HasSubstr("default light rig"));
}

TEST(BareObj, TallImageStillFitsHorizontally) {
    ScratchDir dir;
    const std::string obj =
        dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1\nf 1 2 3\nf 2 4 3\n");
    const Scene s = load_scene(obj, SceneLoadOptions{100, 900});
    EXPECT_EQ(s.camera.width, 100);
    EXPECT_EQ(s.camera.height, 900);
    expect_frames(s);
}

TEST(SceneLoader, MissingCameraFramesTheMeshesWithAWarning) {
    ScratchDir dir;
    dir.write("tri.obj", kTriangleObj);
    const Scene s = load_scene(dir.write("s.json", R"({"meshes": [{"obj": "tri.obj"}],
        "lights": [{"type": "directional", "direction": [0, 0, -1], "radiance": 1}]})"));
    expect_frames(s);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("default camera"));
}

// ---- bad input -------------------------------------------------------------------------------

class SceneErrors : public ::testing::Test {
protected:
    void SetUp() override {
        dir_.write("tri.obj", kTriangleObj);
        write_latlong(dir_.path("sky.exr"), 8, 4);
    }
    // Loads a scene whose "meshes" and "camera" are valid unless `body` replaces them.
    std::string error_of(const std::string& json, const SceneLoadOptions& opts = {}) {
        const std::string path = dir_.write("bad.json", json);
        return input_error_of([&] { load_scene(path, opts); });
    }
    void expect_error(const std::string& json, const std::string& place, const std::string& what) {
        const std::string msg = error_of(json);
        EXPECT_THAT(msg, HasSubstr("bad.json")) << json;
        EXPECT_THAT(msg, HasSubstr(place)) << json;
        EXPECT_THAT(msg, HasSubstr(what)) << json;
    }
    static std::string with_lights(const std::string& lights) {
        return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "meshes": [{"obj": "tri.obj"}],
                   "lights": [)" +
               lights + "]}";
    }
    static std::string with_camera(const std::string& camera) {
        return R"({"camera": )" + camera + R"(, "meshes": [{"obj": "tri.obj"}]})";
    }
    static std::string with_mesh(const std::string& mesh) {
        return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "meshes": [)" + mesh +
               "]}";
    }
    ScratchDir dir_;
};

constexpr const char* kPoint = R"({"type": "point", "position": [0, 1, 0], "intensity": 1})";

TEST_F(SceneErrors, UnknownKeysNameTheirPath) {
    expect_error(with_lights(std::string(kPoint) + "," + kPoint +
                             R"(, {"type": "point", "position": [0, 1, 0],
                 "intensity": 1, "raduis": 3})"),
                 "lights[2].raduis", "unknown key");
    expect_error(with_camera(R"({"position": [0, 0, 5], "look_at": [0, 0, 0], "fov": 40})"),
                 "camera.fov", "unknown key");
    expect_error(with_mesh(R"({"obj": "tri.obj", "rotate": [0, 1, 0]})"), "meshes[0].rotate",
                 "unknown key");
    expect_error(R"({"meshes": [{"obj": "tri.obj"}], "lihgts": []})", "lihgts", "unknown key");
    // A key of another light type is unknown too.
    expect_error(
        with_lights(
            R"({"type": "directional", "direction": [0, -1, 0], "radiance": 1, "position": [0, 0, 0]})"),
        "lights[0].position", "unknown key");
}

TEST_F(SceneErrors, WrongTypesNameTheKeyAndTheExpectedType) {
    expect_error(with_camera(R"({"position": [0, 0, 5], "look_at": [0, 0, 0], "fov_y_deg": "40"})"),
                 "camera.fov_y_deg: expected a number", "got a string");
    expect_error(with_camera(R"({"position": [0, 0], "look_at": [0, 0, 0]})"), "camera.position",
                 "expected an array of 3 numbers");
    expect_error(with_camera(R"({"position": [0, "a", 5], "look_at": [0, 0, 0]})"),
                 "camera.position[1]", "expected a number");
    expect_error(with_camera("[1, 2]"), "camera", "expected an object");
    expect_error(with_mesh(R"({"obj": 5})"), "meshes[0].obj", "expected a string");
    expect_error(with_mesh(R"({"obj": "tri.obj", "scale": "big"})"), "meshes[0].scale",
                 "expected a number or an array");
    expect_error(with_lights(R"({"type": "point", "position": [0, 1, 0], "intensity": "bright"})"),
                 "lights[0].intensity", "expected a number or an array");
    expect_error(with_lights(R"({"type": "environment", "image": "sky.exr", "visible": "yes"})"),
                 "lights[0].visible", "expected true or false");
    expect_error(R"({"meshes": {"obj": "tri.obj"}})", "meshes", "expected an array");
    expect_error("[1, 2, 3]", "bad.json", "JSON object");
    expect_error(R"({"meshes": [{"obj": "tri.obj"}], "specular": "cook-torrance"})", "specular",
                 "\"phong\"");
    expect_error(with_lights(R"({"type": "laser", "position": [0, 1, 0]})"), "lights[0].type",
                 "unknown light type");
}

TEST_F(SceneErrors, RequiredKeysAreNamed) {
    expect_error(with_lights(R"({"type": "point", "intensity": 1})"), "lights[0].position",
                 "required");
    expect_error(with_lights(R"({"position": [0, 1, 0], "intensity": 1})"), "lights[0].type",
                 "required");
    expect_error(with_camera(R"({"position": [0, 0, 5]})"), "camera.look_at", "required");
    expect_error(with_mesh(R"({"scale": 1})"), "meshes[0].obj", "required");
    expect_error(R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}})", "meshes",
                 "required");
    expect_error(R"({"meshes": []})", "meshes", "at least one mesh");
}

TEST_F(SceneErrors, ValuesOutsideTheSpecRanges) {
    auto cam = [](const std::string& extra) {
        return with_camera(R"({"position": [0, 0, 5], "look_at": [0, 0, 0], )" + extra + "}");
    };
    expect_error(cam(R"("width": 0)"), "camera.width", "from 1 to 16384");
    expect_error(cam(R"("height": 16385)"), "camera.height", "from 1 to 16384");
    expect_error(cam(R"("width": 640.5)"), "camera.width", "integer");
    expect_error(cam(R"("width": 16384, "height": 16384)"), "camera.width/height", "64 Mpixels");
    expect_error(cam(R"("fov_y_deg": 180)"), "camera.fov_y_deg", "(0, 180)");
    expect_error(cam(R"("fov_y_deg": 0)"), "camera.fov_y_deg", "(0, 180)");
    expect_error(cam(R"("fov_y_deg": 1e999)"), "line 1, column",
                 "number overflow");  // no double holds it
    expect_error(cam(R"("up": [0, 0, 0])"), "camera.up", "zero vector");
    expect_error(with_camera(R"({"position": [1, 2, 3], "look_at": [1, 2, 3]})"), "camera.look_at",
                 "differ");
    expect_error(
        with_lights(R"({"type": "point", "position": [0, 1, 0], "intensity": [1, -1, 1]})"),
        "lights[0].intensity[1]", ">= 0");
    expect_error(R"({"meshes": [{"obj": "tri.obj"}], "ambient": -0.1})", "ambient", ">= 0");
    expect_error(R"({"meshes": [{"obj": "tri.obj"}], "background": [0, 0, -2]})", "background[2]",
                 ">= 0");
    expect_error(with_lights(R"({"type": "directional", "direction": [0, 0, 0], "radiance": 1})"),
                 "lights[0].direction", "zero vector");
    auto spot = [](const std::string& angles) {
        return with_lights(
            R"({"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "intensity": 1, )" +
            angles + "}");
    };
    expect_error(spot(R"("total_width_deg": 20, "falloff_start_deg": 30)"),
                 "lights[0].falloff_start_deg", "<= total_width_deg");
    expect_error(spot(R"("total_width_deg": 20, "falloff_start_deg": 0)"),
                 "lights[0].falloff_start_deg", "> 0");
    expect_error(spot(R"("total_width_deg": 180, "falloff_start_deg": 10)"),
                 "lights[0].total_width_deg", "< 180");
    expect_error(spot(R"("range": 0)"), "lights[0].range", "> 0");
    expect_error(
        with_lights(R"({"type": "point", "position": [0, 1, 0], "intensity": 1, "range": -2})"),
        "lights[0].range", "> 0");
    expect_error(with_mesh(R"({"obj": "tri.obj", "scale": [1, 0, 1]})"), "meshes[0].scale",
                 "scale of 0");
    expect_error(
        with_lights(R"({"type": "environment", "image": "sky.exr", "resolution": [0, 5]})"),
        "lights[0].resolution[0]", "from 1");
    expect_error(with_lights(R"({"type": "environment", "image": "sky.exr", "resolution": [8]})"),
                 "lights[0].resolution", "[width, height]");
    expect_error(with_lights(R"({"type": "environment", "image": "sky.exr", "scale": -1})"),
                 "lights[0].scale", ">= 0");
    expect_error(with_lights(R"({"type": "environment", "image": "sky.exr", "method": "mc"})"),
                 "lights[0].method", "\"exact\"");
}

TEST_F(SceneErrors, NotJsonNamesTheLineAndColumn) {
    expect_error(
        "{\n  \"meshes\": [\n    {\"obj\": \"tri.obj\"}\n    {\"obj\": \"tri.obj\"}\n  ]\n}\n",
        "line 4, column 5", "not valid JSON");
    expect_error("{\"meshes\": [", "line 1", "not valid JSON");
    expect_error(std::string("\x89PNG\r\n\x1a\n\0\0\0", 11), "line 1, column 1", "not valid JSON");
    const std::string msg = error_of(std::string("\x89PNG\r\n\x1a\n\0\0\0", 11));
    for (char c : msg) EXPECT_TRUE(c >= 0x20 && c < 0x7F) << "raw byte in the message: " << msg;
    expect_error("", "bad.json", "not valid JSON");
}

TEST_F(SceneErrors, DuplicateKeysAreErrors) {
    expect_error(
        with_camera(R"({"position": [0, 0, 5], "look_at": [0, 0, 0], "width": 10, "width": 20})"),
        "camera.width", "duplicate key");
    expect_error(with_lights(std::string(kPoint) + R"(, {"type": "point", "type": "spot"})"),
                 "lights[1].type", "duplicate key");
}

TEST_F(SceneErrors, MissingFilesNameTheKeyAndTheResolvedPath) {
    std::string msg = error_of(with_mesh(R"({"obj": "tri.obj"}, {"obj": "models/absent.obj"})"));
    EXPECT_THAT(msg, HasSubstr("bad.json"));
    EXPECT_THAT(msg, HasSubstr("meshes[1].obj"));
    EXPECT_THAT(msg, HasSubstr(dir_.path("models/absent.obj")));
    msg = error_of(with_lights(R"({"type": "environment", "image": "nosky.exr"})"));
    EXPECT_THAT(msg, HasSubstr("lights[0].image"));
    EXPECT_THAT(msg, HasSubstr(dir_.path("nosky.exr")));
    EXPECT_THAT(input_error_of([&] { load_scene(dir_.path("absent.json")); }),
                HasSubstr("absent.json"));
    EXPECT_THAT(input_error_of([&] { load_scene(dir_.path("absent.obj")); }),
                HasSubstr("not found"));
}

TEST_F(SceneErrors, ErrorsInsideAnObjNameTheObjAndItsLine) {
    dir_.write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    const std::string msg = error_of(with_mesh(R"({"obj": "broken.obj"})"));
    EXPECT_THAT(msg, HasSubstr("broken.obj: line 3"));
}

TEST_F(SceneErrors, OverridesAreRangeChecked) {
    const std::string ok = with_camera(R"({"position": [0, 0, 5], "look_at": [0, 0, 0]})");
    EXPECT_THAT(error_of(ok, SceneLoadOptions{-1, 0}), HasSubstr("--width"));
    EXPECT_THAT(error_of(ok, SceneLoadOptions{0, 20000}), HasSubstr("--height"));
    EXPECT_THAT(error_of(ok, SceneLoadOptions{16384, 16384}), HasSubstr("64 Mpixels"));
    const std::string obj = dir_.path("tri.obj");
    EXPECT_THAT(input_error_of([&] {
                    load_scene(obj, SceneLoadOptions{0, 99999});
                }),
                HasSubstr("--height"));
}

}  // namespace
}  // namespace clshade
