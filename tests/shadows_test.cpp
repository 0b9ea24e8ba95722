// Shadows (SPEC §3.5, docs/shadows.md): the settings and their errors, the rasterizer's
// depth-only mode against exact depths, the lookup's biases (no acne on a plane lit at up to 80°,
// no light leaking under a caster), the exact visibility, and the kernels against the
// reference's own lookup of the same maps with validate's approximations.shadows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "host/app/pipeline.h"
#include "host/gpu/lights.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/loaders_test_util.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

// A scene file with one light object `light` over a one-triangle OBJ.
std::string scene_with_light(const ScratchDir& dir, const std::string& light) {
    dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
    return dir.write("s.json", R"({"camera": {"position": [0, 2, 3], "look_at": [0, 0, 0]},
        "meshes": [{"obj": "t.obj"}], "lights": [)" +
                                   light + "]}");
}

TEST(ShadowSettings, DefaultsAndEveryKey) {
    ScratchDir dir;
    Scene s = load_scene(
        scene_with_light(dir, R"({"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0],
                 "intensity": 1, "shadows": true})"));
    const ShadowSettings* st = s.lights[0].shadow_settings();
    ASSERT_TRUE(st);
    EXPECT_TRUE(st->enabled);
    EXPECT_EQ(st->resolution, 2048);
    EXPECT_EQ(st->filter, ShadowSettings::Filter::Pcf);
    EXPECT_EQ(st->lookup_radius(), 1);
    s = load_scene(scene_with_light(
        dir, R"({"type": "point", "position": [0, 3, 0], "intensity": 1, "shadows": true,
                 "shadow_map": {"resolution": 512, "filter": "hard", "bias": 1,
                                "slope_bias": 2, "normal_offset": 0.25}})"));
    st = s.lights[0].shadow_settings();
    EXPECT_EQ(st->resolution, 512);
    EXPECT_EQ(st->lookup_radius(), 0);
    EXPECT_EQ(st->bias, 1.0);
    EXPECT_EQ(st->slope_bias, 2.0);
    EXPECT_EQ(st->normal_offset, 0.25);
    s = load_scene(scene_with_light(dir, R"({"type": "directional", "direction": [0, -1, 0],
                                             "radiance": 1})"));
    EXPECT_FALSE(s.lights[0].shadowed());
}

TEST(ShadowSettings, BadValuesNameTheirPlace) {
    ScratchDir dir;
    auto error = [&](const std::string& light) {
        const std::string path = scene_with_light(dir, light);
        return input_error_of([&] { load_scene(path); });
    };
    const std::string spot =
        R"({"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "intensity": 1, )";
    EXPECT_NE(error(spot + R"("shadows": 1})").find("lights[0].shadows"), std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": {"raduis": 1}})").find("lights[0].shadow_map.raduis"),
              std::string::npos);
    EXPECT_NE(
        error(spot + R"("shadow_map": {"filter": "vsm"}})").find("lights[0].shadow_map.filter"),
        std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": {"filter": "hard", "radius": 2}})")
                  .find("lights[0].shadow_map.radius"),
              std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": {"resolution": 100000}})")
                  .find("lights[0].shadow_map.resolution"),
              std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": {"bias": -1}})").find("lights[0].shadow_map.bias"),
              std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": {"radius": 2.5}})").find("lights[0].shadow_map.radius"),
              std::string::npos);
    EXPECT_NE(error(spot + R"("shadow_map": 3})").find("lights[0].shadow_map"), std::string::npos);
    // A cube map's faces are at most 4096.
    EXPECT_NE(error(R"({"type": "point", "position": [0, 3, 0], "intensity": 1,
                        "shadow_map": {"resolution": 8192}})")
                  .find("lights[0].shadow_map.resolution"),
              std::string::npos);
    EXPECT_NE(error(R"({"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0],
                        "intensity": 1, "total_width_deg": 80, "falloff_start_deg": 70,
                        "shadow_map": {"resolution": 8192}})")
                  .find("lights[0].shadow_map.resolution"),
              std::string::npos);
}

// A W × W checker-free plane z = depth seen by an orthographic or perspective depth view along −Z.
Scene quad_at(float z, float half) {
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_grid(s, 7, 5, {-half, -half, z}, {2 * half, 0, 0}, {0, 2 * half, 0});
    meshes::update_bounds(s);
    return s;
}

// A perspective depth view from the origin along −Z (right +X, up +Y), a 60° field across
// `resolution` texels.
DepthView view_along_minus_z(int resolution) {
    DepthView v;
    v.eye = glm::dvec3(0.0);
    v.forward = {0, 0, -1};
    v.right = {1, 0, 0};
    v.up = {0, 1, 0};
    v.resolution = resolution;
    v.scale = 0.5 * resolution / std::tan(glm::radians(30.0));
    return v;
}

TEST(DepthRaster, PerspectiveDepthIsThePlanesDepthAtEveryTexelCentre) {
    // A plane tilted about X through (0, 0, −3): its depth along −Z at the ray through texel
    // (i, j) is known in closed form.
    Scene s;
    meshes::ensure_default_material(s);
    const float tilt = 0.4f;  // z = −3 + tilt·y
    meshes::add_grid(s, 9, 9, {-4, -4, -3 - 4 * tilt}, {8, 0, 0}, {0, 8, 8 * tilt});
    meshes::update_bounds(s);
    const DepthView v = view_along_minus_z(64);
    const std::vector<float> d = rasterize_depth(s, v);
    ASSERT_EQ(d.size(), 64u * 64u);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            // The ray (x, y, −1)·z with x = (i + 0.5 − 32)/scale, y = (32 − j − 0.5)/scale meets
            // z = 3 − tilt·y·z, i.e. z = 3 / (1 + tilt·y).
            const double y = (32.0 - j - 0.5) / v.scale;
            const double z = 3.0 / (1.0 + tilt * y);
            EXPECT_NEAR(d[j * 64 + i], z, 1e-5 * z) << i << ", " << j;
        }
}

// The same plane as a fine mesh (cells of about a texel): most triangles are tiny ones
// whose covered centres go straight into their 32-row band as fragments, also those whose
// 2 × 2 box straddles two bands (rows 31 and 32). One thread, so the bands are merged in order
// (a fragment filed under the wrong band would be cleared by the next), and two.
TEST(DepthRaster, TinyTrianglesAcrossBandsGiveThePlanesDepthAtEveryTexelCentre) {
    Scene s;
    meshes::ensure_default_material(s);
    const float tilt = 0.4f;  // z = −3 + tilt·y
    // Its cells turned 20° in the plane, so that their rows do not line up with the texels'.
    const glm::vec3 e1(1, 0, 0), e2(0, 1, tilt);
    const float c = std::cos(glm::radians(20.0f)), sn = std::sin(glm::radians(20.0f));
    const glm::vec3 du = 7.0f * (c * e1 + sn * e2), dv = 7.0f * (-sn * e1 + c * e2);
    meshes::add_grid(s, 170, 170, glm::vec3(0, 0, -3) - 0.5f * (du + dv), du, dv);
    meshes::update_bounds(s);
    const DepthView v = view_along_minus_z(96);
    for (int threads : {1, 2}) {
        RasterOptions o;
        o.threads = threads;
        const std::vector<float> d = rasterize_depth(s, v, o);
        ASSERT_EQ(d.size(), 96u * 96u);
        for (int j = 0; j < 96; ++j)
            for (int i = 0; i < 96; ++i) {
                const double y = (48.0 - j - 0.5) / v.scale;
                const double z = 3.0 / (1.0 + tilt * y);
                ASSERT_NEAR(d[j * 96 + i], z, 1e-5 * z) << i << ", " << j << ", " << threads;
            }
    }
}

TEST(DepthRaster, OrthographicDepthAndEmptyTexels) {
    const Scene s = quad_at(-2.5f, 1.0f);  // covers x, y in [−1, 1]
    DepthView v;
    v.orthographic = true;
    v.eye = {0, 0, 1};
    v.forward = {0, 0, -1};
    v.right = {1, 0, 0};
    v.up = {0, 1, 0};
    v.resolution = 32;
    v.scale = 8.0;  // 32 texels over [−2, 2]: the quad covers the middle 16 × 16
    v.range = 10.0;
    const std::vector<float> d = rasterize_depth(s, v);
    int covered = 0;
    for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
            const bool inside = i >= 8 && i < 24 && j >= 8 && j < 24;
            if (inside) {
                EXPECT_NEAR(d[j * 32 + i], 3.5f, 1e-5) << i << ", " << j;
                ++covered;
            } else {
                EXPECT_EQ(d[j * 32 + i], kDepthEmpty) << i << ", " << j;
            }
        }
    EXPECT_EQ(covered, 256);
}

TEST(DepthRaster, CubeMapAroundTheLightSeesTheBoxOnEveryTexelOfEveryFace) {
    // A point light at the centre of the cube [−1, 1]³: every face's texel sees a wall at depth 1
    // along that face's axis — watertight (no empty texel) across the 12 triangles' shared edges.
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_cube(s, glm::scale(glm::mat4(1.0f), glm::vec3(1.0f)));
    meshes::update_bounds(s);
    ShadowSettings st;
    st.resolution = 48;
    const ShadowMap m = cube_shadow_map(s, glm::dvec3(0.0), st);
    ASSERT_EQ(m.faces, 6);
    ASSERT_EQ(m.depth.size(), 6u * 48 * 48);
    for (size_t k = 0; k < m.depth.size(); ++k) ASSERT_NEAR(m.depth[k], 1.0f, 1e-6) << k;
}

// A plane y = 0 of 2 × 2 units, seen by a camera from above; a caster optionally above it.
Scene plane_scene(bool caster) {
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_grid(s, 16, 16, {-1, 0, -1}, {2, 0, 0}, {0, 0, 2});
    if (caster)
        meshes::add_cube(s, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0.15f, 0)) *
                                glm::scale(glm::mat4(1.0f), glm::vec3(0.15f)));
    meshes::update_bounds(s);
    s.camera.position = {0, 2.5f, 0.01f};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov_y_deg = 50;
    s.camera.width = 96;
    s.camera.height = 96;
    return s;
}

// The light `kind` ("directional", "spot", "point") at angle `deg` from the plane's normal.
Light light_at(const std::string& kind, double deg, const ShadowSettings& st) {
    const double a = glm::radians(deg);
    const glm::dvec3 toward(std::sin(a), std::cos(a), 0.3 * std::sin(a));
    const glm::dvec3 to_light = glm::normalize(toward);
    if (kind == "directional") {
        DirectionalLight d;
        d.direction = glm::vec3(-to_light);
        d.radiance = glm::vec3(1.0f);
        d.shadow = st;
        return d;
    }
    const glm::dvec3 pos = to_light * 3.0;
    if (kind == "spot") {
        SpotLight l;
        l.position = glm::vec3(pos);
        l.direction = glm::vec3(-to_light);
        l.intensity = glm::vec3(1.0f);
        l.total_width_deg = 70;
        l.falloff_start_deg = 60;
        l.shadow = st;
        return l;
    }
    PointLight p;
    p.position = glm::vec3(pos);
    p.intensity = glm::vec3(1.0f);
    p.shadow = st;
    return p;
}

TEST(ShadowLookup, APlaneLitAtUpTo80DegreesDoesNotShadowItself) {
    // SPEC §3.5 issue goal: no pixel that exact visibility lights is self-shadowed ("acne"), for
    // every map kind and both filters, at default biases, over the camera's view of the plane.
    for (const char* kind : {"directional", "spot", "point"})
        for (ShadowSettings::Filter filter :
             {ShadowSettings::Filter::Pcf, ShadowSettings::Filter::Hard})
            for (double deg : {0.0, 30.0, 60.0, 70.0, 80.0}) {
                Scene s = plane_scene(false);
                ShadowSettings st;
                st.enabled = true;
                st.resolution = 512;
                st.filter = filter;
                s.lights = {light_at(kind, deg, st)};
                const ShadowMaps maps = build_shadow_maps(s);
                const ShadowMap* m = maps.find(0, 0);
                ASSERT_TRUE(m);
                const reference::ExactVisibility exact(s);
                const glm::dvec3 N(0, 1, 0);
                std::mt19937 rng(7);
                std::uniform_real_distribution<double> xz(-0.95, 0.95);
                int shadowed = 0;
                for (int k = 0; k < 4000; ++k) {
                    const glm::dvec3 P(xz(rng), 0.0, xz(rng));
                    glm::dvec3 vL;
                    if (const auto* d = s.lights[0].as<DirectionalLight>())
                        vL = -glm::normalize(glm::dvec3(d->direction));
                    else if (const auto* sp = s.lights[0].as<SpotLight>())
                        vL = glm::normalize(glm::dvec3(sp->position) - P);
                    else
                        vL = glm::normalize(glm::dvec3(s.lights[0].as<PointLight>()->position) - P);
                    if (glm::dot(N, vL) <= 0.0) continue;
                    ASSERT_EQ(exact.visibility(P, vL, 10.0), 1.0);
                    if (reference::shadow_map_visibility(*m, P, N, vL) < 1.0 - 1e-9) ++shadowed;
                }
                EXPECT_EQ(shadowed, 0) << kind << " at " << deg << " degrees, filter "
                                       << (filter == ShadowSettings::Filter::Hard ? "hard" : "pcf");
            }
}

TEST(ShadowLookup, BiasesZeroedShowAcneSoTheTestAboveCanFail) {
    Scene s = plane_scene(false);
    ShadowSettings st;
    st.enabled = true;
    st.resolution = 512;
    st.bias = st.slope_bias = st.normal_offset = 0.0;
    s.lights = {light_at("directional", 60.0, st)};
    const ShadowMaps maps = build_shadow_maps(s);
    int shadowed = 0;
    const glm::dvec3 vL =
        -glm::normalize(glm::dvec3(s.lights[0].as<DirectionalLight>()->direction));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> xz(-0.9, 0.9);
    for (int k = 0; k < 2000; ++k)
        if (reference::shadow_map_visibility(*maps.find(0, 0), {xz(rng), 0.0, xz(rng)}, {0, 1, 0},
                                             vL) < 1.0)
            ++shadowed;
    EXPECT_GT(shadowed, 200);
}

TEST(ShadowLookup, ShadowsStayAttachedToTheirCaster) {
    // "Peter-panning": a box standing on the plane, lit at 45°. Points of the plane that exact
    // visibility darkens must be dark in the map too, up to a band of a few texels at the shadow's
    // outline — also right next to the box, where a too-large offset would let light through.
    for (const char* kind : {"directional", "spot", "point"}) {
        Scene s = plane_scene(true);
        ShadowSettings st;
        st.enabled = true;
        st.resolution = 1024;
        s.lights = {light_at(kind, 45.0, st)};
        const ShadowMaps maps = build_shadow_maps(s);
        const reference::ExactVisibility exact(s);
        const VisibilityBuffer vis = rasterize(s);
        const reference::VisibilityMismatch mm =
            reference::visibility_mismatch(s, vis, maps, exact);
        EXPECT_GT(mm.covered, 5000u);
        // A 1024² map over this 96² view: the outline's band is a larger share than in the
        // examples (docs/shadows.md has their numbers).
        EXPECT_LE(mm.fraction(), 0.01) << kind;
        // The box's own shadow exists: some plane points are dark both ways.
        int dark = 0;
        const glm::dvec3 N(0, 1, 0);
        for (double x = -0.5; x <= 0.5; x += 0.01) {
            const glm::dvec3 P(x, 0.0, 0.0);
            glm::dvec3 vL;
            double dist = 1e30;
            if (const auto* d = s.lights[0].as<DirectionalLight>())
                vL = -glm::normalize(glm::dvec3(d->direction));
            else {
                const glm::dvec3 lp = s.lights[0].is<SpotLight>()
                                          ? glm::dvec3(s.lights[0].as<SpotLight>()->position)
                                          : glm::dvec3(s.lights[0].as<PointLight>()->position);
                vL = glm::normalize(lp - P);
                dist = glm::length(lp - P);
            }
            if (exact.visibility(P, vL, dist) == 0.0 &&
                reference::shadow_map_visibility(*maps.find(0, 0), P, N, vL) < 0.5)
                ++dark;
        }
        EXPECT_GT(dark, 5) << kind;
    }
}

TEST(ExactVisibility, SegmentsAndRaysWithTheirEndsMovedInward) {
    Scene s = plane_scene(true);  // box [−0.15, 0.15] × [0, 0.3] × [−0.15, 0.15]
    const reference::ExactVisibility exact(s);
    // Under the box, toward a light above it: blocked. Beside it: free.
    EXPECT_EQ(exact.visibility({0, 0, 0}, {0, 1, 0}, 3.0), 0.0);
    EXPECT_EQ(exact.visibility({0.5, 0, 0}, {0, 1, 0}, 3.0), 1.0);
    // A point on the box's top toward the light: its own surface does not block (tnear offset).
    EXPECT_EQ(exact.visibility({0, 0.3, 0}, {0, 1, 0}, 3.0), 1.0);
    // From beside the box toward its side face at z = 0.15, 0.35 away: a light behind the box
    // is blocked, one before the face is not, and so is a ray (directional light) through it.
    const glm::dvec3 side(0, 0.15, 0.5), toward(0, 0, -1);
    EXPECT_EQ(exact.visibility(side, toward, 1.0), 0.0);
    EXPECT_EQ(exact.visibility(side, toward, 0.3), 1.0);
    EXPECT_EQ(exact.visibility(side, toward, std::numeric_limits<double>::infinity()), 0.0);
    // The segment's far end moves inward too: a light on the face itself does not shadow.
    EXPECT_EQ(exact.visibility(side, toward, 0.35), 1.0);
}

// A floor (y = 0) under a quad at y = 1 over [−1, 1]² whose map_d cuts away its x < 0 half,
// lit from above by a shadowed directional light.
Scene cut_out_over_floor() {
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_grid(s, 8, 8, {-2, 0, -2}, {4, 0, 0}, {0, 0, 4});
    meshes::add_quad(s, {{{-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}}},
                     meshes::add_half_cut_material(s), true);
    meshes::update_bounds(s);
    s.camera.position = {0.2f, 0.8f, 3.5f};  // below the quad: it sees the floor under it
    s.camera.look_at = {0, 0, 0};
    s.camera.fov_y_deg = 50;
    s.camera.width = 160;
    s.camera.height = 120;
    ShadowSettings st;
    st.enabled = true;
    st.resolution = 512;
    DirectionalLight d;
    d.direction = glm::normalize(glm::vec3(0.1f, -1.0f, 0.05f));
    d.radiance = glm::vec3(1.0f);
    d.shadow = st;
    s.lights = {d};
    return s;
}

// map_d holes let light through (SPEC §3.6): the exact visibility's rays pass where d × alpha
// < 0.5, and the directional light's orthographic map sees the same holes, so validate finds
// the map's shadow where the exact one is (the floor under the hole lit, under the rest dark).
TEST(ExactVisibility, CutOutHolesLetTheLightThroughAndTheMapsSeeThem) {
    const Scene s = cut_out_over_floor();
    const reference::ExactVisibility exact(s);
    const glm::dvec3 up(0, 1, 0);
    const double inf = std::numeric_limits<double>::infinity();
    EXPECT_EQ(exact.visibility({-0.5, 0, 0.2}, up, inf), 1.0) << "under the hole";
    EXPECT_EQ(exact.visibility({0.5, 0, 0.2}, up, inf), 0.0) << "under the opaque half";
    EXPECT_EQ(exact.visibility({1.5, 0, 0.2}, up, inf), 1.0) << "beside the quad";
    const VisibilityBuffer vis = rasterize(s);
    FramePipeline pipeline(-1);
    const Validation v = pipeline.validate(s, vis, {});
    EXPECT_TRUE(v.metrics.pass) << v.json.dump(2);
    const nlohmann::json& a = v.json["approximations"]["shadows"];
    EXPECT_LE(a["visibility_mismatch"].get<double>(), 0.01) << a.dump(2);
    // Both halves of the floor under the quad are seen, one lit, one in shadow.
    const CameraFrame f = make_camera_frame(s.camera);
    size_t lit = 0, dark = 0;
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const size_t p = size_t(y) * f.width + x;
            const std::uint32_t prim = vis.prim[p];
            if (prim == VisibilityBuffer::kMiss || prim >= s.triangles.size() - 2) continue;
            const glm::dvec3 d = f.ray_direction(x + 0.5, y + 0.5);
            const double t = -f.eye.y / d.y;  // the floor y = 0
            const glm::dvec3 P = f.eye + t * d;
            if (std::abs(P.z) > 0.8 || std::abs(P.x) > 0.8 || std::abs(P.x) < 0.2) continue;
            (P.x < 0 ? lit : dark) += 1;
            if (P.x < 0)
                EXPECT_GT(v.kernel.rgb[p * 3], 0.5) << x << ", " << y << ": under the hole";
            else
                EXPECT_LT(v.kernel.rgb[p * 3], 0.05) << x << ", " << y << ": under the quad";
        }
    EXPECT_GT(lit, 50u);
    EXPECT_GT(dark, 50u);
}

// A floor, two spheres and a box under a spot, a point and a directional light, all shadowed.
Scene shadowed_scene(ShadowSettings::Filter filter, int radius, int resolution = 1024) {
    Scene s;
    meshes::ensure_default_material(s);
    Material shiny;
    shiny.Kd = {0.3f, 0.4f, 0.8f};
    shiny.Ks = {0.5f, 0.5f, 0.5f};
    shiny.Ns = 60;
    s.materials.push_back(shiny);
    meshes::add_grid(s, 20, 20, {-3, 0, -3}, {6, 0, 0}, {0, 0, 6});
    const size_t floor_tris = s.triangles.size();
    meshes::add_uv_sphere(s, 800,
                          glm::translate(glm::mat4(1.0f), glm::vec3(-0.8f, 0.7f, 0)) *
                              glm::scale(glm::mat4(1.0f), glm::vec3(0.6f)));
    for (size_t t = floor_tris; t < s.triangles.size(); ++t) s.triangles[t].material = 1;
    meshes::add_icosphere(s, 3,
                          glm::translate(glm::mat4(1.0f), glm::vec3(0.9f, 0.45f, 0.4f)) *
                              glm::scale(glm::mat4(1.0f), glm::vec3(0.45f)));
    meshes::add_cube(s, glm::translate(glm::mat4(1.0f), glm::vec3(0.2f, 0.25f, -1.0f)) *
                            glm::scale(glm::mat4(1.0f), glm::vec3(0.25f)));
    meshes::update_bounds(s);
    s.camera.position = {0.5f, 2.6f, 4.5f};
    s.camera.look_at = {0, 0.4f, 0};
    s.camera.fov_y_deg = 45;
    s.camera.width = 160;
    s.camera.height = 90;
    s.ambient = glm::vec3(0.03f);
    ShadowSettings st;
    st.enabled = true;
    st.resolution = resolution;
    st.filter = filter;
    st.radius = radius;
    PointLight p;
    p.position = {2.0f, 3.0f, 2.0f};
    p.intensity = glm::vec3(8.0f);
    p.shadow = st;
    SpotLight sp;
    sp.position = {-1.5f, 3.5f, 1.0f};
    sp.direction = glm::normalize(glm::vec3(0.4f, -1.0f, -0.3f));
    sp.intensity = glm::vec3(12.0f);
    sp.total_width_deg = 35;
    sp.falloff_start_deg = 25;
    sp.shadow = st;
    DirectionalLight d;
    d.direction = glm::normalize(glm::vec3(-0.5f, -1.0f, -0.4f));
    d.radiance = glm::vec3(0.4f);
    d.shadow = st;
    s.lights = {p, sp, d};
    return s;
}

void expect_validates(const Scene& scene, ShaderLayout layout, const std::string& what) {
    const VisibilityBuffer vis = rasterize(scene);
    FramePipeline pipeline(-1, layout);
    const Validation v = pipeline.validate(scene, vis, {});
    EXPECT_TRUE(v.metrics.pass) << what << ": " << v.json.dump(2);
    EXPECT_LE(v.metrics.max_rel_err, 1e-3) << what;
    ASSERT_TRUE(v.json.contains("approximations")) << what;
    const nlohmann::json& a = v.json["approximations"]["shadows"];
    EXPECT_EQ(a["method"], "shadow-map");
    EXPECT_EQ(a["pixels"], v.metrics.covered);
    EXPECT_EQ(a["maps"], 3);
    EXPECT_LE(a["visibility_mismatch"].get<double>(), 0.01) << what;  // 1024² maps, 160 × 90
    EXPECT_GT(a["mean_rel_err"].get<double>(), 0.0) << what << ": the maps are not exact";
    // The shadows are there: the shadowed kernel image is darker than the unshadowed reference
    // in many pixels.
    const reference::Image local = reference::shade(scene, vis);
    size_t darker = 0;
    for (size_t p = 0; p < v.kernel.covered.size(); ++p)
        if (v.kernel.covered[p] && v.kernel.rgb[p * 3] < 0.9 * local.rgb[p * 3]) ++darker;
    EXPECT_GT(darker, v.metrics.covered / 20) << what;
}

TEST(KernelShadows, ValidateAgainstTheReferencesOwnLookup) {
    expect_validates(shadowed_scene(ShadowSettings::Filter::Pcf, 1), {}, "pcf 1");
    expect_validates(shadowed_scene(ShadowSettings::Filter::Pcf, 2), {}, "pcf 2");
    expect_validates(shadowed_scene(ShadowSettings::Filter::Hard, 1), {}, "hard");
}

TEST(KernelShadows, ResolutionsThatAreNoMultipleOfTheTileValidate) {
    // The device stores each face padded to a multiple of CLS_SHADOW_TILE texels a side: the
    // clamped taps at the right and bottom edges must still read the map's own last texels.
    expect_validates(shadowed_scene(ShadowSettings::Filter::Pcf, 1, 1023), {}, "pcf 1, 1023²");
    expect_validates(shadowed_scene(ShadowSettings::Filter::Hard, 1, 1022), {}, "hard, 1022²");
    expect_validates(shadowed_scene(ShadowSettings::Filter::Pcf, 2, 1021), {}, "pcf 2, 1021²");
}

TEST(ShadowTexels, TilesHoldEveryTexelAtItsDocumentedOffset) {
    // kernels/shadow.h: texel (i, j) of face f at f·Rp² + 16·⌊i/4⌋ + i mod 4 + 4·Rp·⌊j/4⌋ +
    // 4·(j mod 4), Rp = R rounded up to a multiple of 4; the padding holds kEmpty.
    for (const int R : {1, 4, 6, 9}) {
        ShadowMap m;
        m.resolution = R;
        m.faces = 2;
        m.depth.resize(size_t(R) * R * 2);
        for (size_t k = 0; k < m.depth.size(); ++k) m.depth[k] = float(k);
        const int Rp = (R + 3) / 4 * 4;
        ASSERT_EQ(device_shadow_texels(m), size_t(Rp) * Rp * 2) << R;
        std::vector<float> dst(device_shadow_texels(m), std::nanf(""));
        const size_t rows = size_t(Rp / 4) * 2;          // rows of tiles, both faces
        tile_shadow_texels(m, 0, rows / 2, dst.data());  // in two calls, as two threads would
        tile_shadow_texels(m, rows / 2, rows, dst.data());
        std::vector<bool> seen(dst.size(), false);
        for (int f = 0; f < 2; ++f)
            for (int j = 0; j < R; ++j)
                for (int i = 0; i < R; ++i) {
                    const size_t at = size_t(f) * Rp * Rp + 16 * (i / 4) + i % 4 +
                                      4 * size_t(Rp) * (j / 4) + 4 * (j % 4);
                    ASSERT_EQ(dst[at], m.depth[(size_t(f) * R + j) * R + i])
                        << R << " " << i << " " << j;
                    seen[at] = true;
                }
        for (size_t k = 0; k < dst.size(); ++k) {
            if (!seen[k]) {
                ASSERT_EQ(dst[k], ShadowMap::kEmpty) << R << " padding " << k;
            }
        }
    }
}

TEST(KernelShadows, OneLaneLayoutAgrees) {
    ShaderLayout gpu;
    gpu.lanes = 1;
    gpu.local = 16;
    expect_validates(shadowed_scene(ShadowSettings::Filter::Pcf, 1), gpu, "1 lane");
}

TEST(KernelShadows, WideSpotUsesACubeMap) {
    Scene s = shadowed_scene(ShadowSettings::Filter::Pcf, 1);
    s.lights[1].as<SpotLight>()->total_width_deg = 100;
    s.lights[1].as<SpotLight>()->falloff_start_deg = 80;
    const ShadowMaps maps = build_shadow_maps(s);
    EXPECT_EQ(maps.find(1, 0)->kind, ShadowMap::Kind::Cube);
    expect_validates(s, {}, "wide spot");
}

TEST(DepthRaster, IntoWritesEveryTexelWhateverTheArrayHeld) {
    // rasterize_depth_into is given arrays with any contents (a previous frame's map): covered
    // texels, empty ones and a scene with nothing to rasterize all overwrite the NaNs put there.
    const Scene s = quad_at(-2.5f, 1.0f);
    DepthView v;
    v.orthographic = true;
    v.eye = {0, 0, 1};
    v.forward = {0, 0, -1};
    v.right = {1, 0, 0};
    v.up = {0, 1, 0};
    v.resolution = 40;
    v.scale = 8.0;
    v.range = 10.0;
    const std::vector<float> fresh = rasterize_depth(s, v);
    for (const Scene& scene : {s, Scene{}}) {
        std::vector<float> d(40 * 40, std::nanf(""));
        rasterize_depth_into(scene, v, d.data());
        for (size_t k = 0; k < d.size(); ++k)
            ASSERT_EQ(d[k], scene.triangles.empty() ? kDepthEmpty : fresh[k]) << k;
    }
}

TEST(ShadowMaps, ASpareFrameChangesNoTexelAndLendsItsMemory) {
    // build_shadow_maps with a previous frame's maps as the spare (as FramePipeline passes them):
    // the same bits as without, for lights of every kind, whether the spare's maps have the same
    // size, another size, or none at a slot; where a size matches, the new map has the spare's
    // memory (no fresh allocation a frame).
    Scene s = plane_scene(true);
    ShadowSettings st;
    st.enabled = true;
    st.resolution = 128;
    s.lights = {light_at("spot", 30.0, st), light_at("point", 45.0, st),
                light_at("directional", 60.0, st)};
    const ShadowMaps fresh = build_shadow_maps(s);

    Scene other = s;
    ShadowSettings big = st;
    big.resolution = 256;
    other.lights = {light_at("spot", 50.0, st), light_at("point", 20.0, big)};  // no third light
    ShadowMaps spare = build_shadow_maps(other);
    for (auto& per_light : spare.per_light)
        for (ShadowMap& m : per_light) std::fill(m.depth.begin(), m.depth.end(), std::nanf(""));
    const float* spot_memory = spare.per_light[0][0].depth.data();

    const ShadowMaps reused = build_shadow_maps(s, {}, &spare);
    ASSERT_EQ(reused.per_light.size(), fresh.per_light.size());
    for (size_t i = 0; i < fresh.per_light.size(); ++i) {
        ASSERT_EQ(reused.per_light[i].size(), fresh.per_light[i].size()) << i;
        for (size_t j = 0; j < fresh.per_light[i].size(); ++j) {
            const std::vector<float>& a = fresh.per_light[i][j].depth;
            const std::vector<float>& b = reused.per_light[i][j].depth;
            ASSERT_EQ(a.size(), b.size()) << i;
            EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << i;
        }
    }
    EXPECT_EQ(reused.per_light[0][0].depth.data(), spot_memory);
}

TEST(ShadowMaps, AFrameLoopWritesItsMapsOverTheLastFramesDeviceBuffer) {
    // FramePipeline lends a recycled frame's device texel buffer to the next frame's upload: the
    // same cl_mem, the same image bits as a fresh upload's, and one of another scene (more
    // texels than the buffer holds) gets a new buffer.
    const Scene s = shadowed_scene(ShadowSettings::Filter::Pcf, 1);
    const VisibilityBuffer vis = rasterize(s);
    FramePipeline pipeline;
    const DeviceScene& device = pipeline.device_scene(s);
    auto shade = [&](const DeviceLights& lights) {
        ImageAccumulator acc(vis.width, vis.height, false);
        pipeline.shader().shade_frame(s, device, lights, vis, false, acc);
        return acc.image.rgb;
    };
    FrameLights first = pipeline.frame_lights(s, device);
    ASSERT_GT(first.shadowed.shadow_map_count, 0u);
    const std::vector<float> expected = shade(*first.lights);
    const cl_mem buffer = first.shadowed.shadow_texels();
    pipeline.recycle(std::move(first));
    FrameLights second = pipeline.frame_lights(s, device);
    EXPECT_EQ(second.shadowed.shadow_texels(), buffer);
    EXPECT_EQ(shade(*second.lights), expected);
    pipeline.recycle(std::move(second));

    Scene bigger = shadowed_scene(ShadowSettings::Filter::Pcf, 1, 2048);
    FrameLights third = pipeline.frame_lights(bigger, pipeline.device_scene(bigger));
    EXPECT_NE(third.shadowed.shadow_texels(), buffer);
}

}  // namespace
}  // namespace clshade
