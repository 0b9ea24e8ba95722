// clshade — the reference's environment light (SPEC §3.3) and visible background.
#include <gtest/gtest.h>

#include "env_test_util.h"
#include "loaders/environment.h"
#include "reference/reference.h"

namespace clshade::reference {
namespace {

namespace et = env_testing;

std::shared_ptr<const EnvironmentMap> make_map(int W, int H, std::vector<float> rgb) {
    auto m = std::make_shared<EnvironmentMap>();
    m->width = m->image_width = W;
    m->height = m->image_height = H;
    m->rgb = std::move(rgb);
    return m;
}

Scene scene_with_env(std::shared_ptr<const EnvironmentMap> map, float scale = 1,
                     float rotation = 0) {
    Scene s;
    s.materials.resize(1);
    EnvironmentLight l;
    l.map = std::move(map);
    l.scale = scale;
    l.rotation_deg = rotation;
    s.lights.push_back(l);
    return s;
}

SurfacePoint point_facing(const glm::dvec3& N, const glm::dvec3& V, double Ks = 0, double Ns = 1) {
    SurfacePoint p;
    p.P = glm::dvec3(0);
    p.N = glm::normalize(N);
    p.V = glm::normalize(V);
    p.Ka = p.Ke = glm::dvec3(0);
    p.Kd = glm::dvec3(0.7, 0.5, 0.25);
    p.Ks = glm::dvec3(Ks);
    p.Ns = Ns;
    return p;
}

TEST(EnvironmentLight, UniformRadianceOneGivesKdTimesTheCosineSumWhichIsNearPi) {
    const int W = 64, H = 32;
    const Scene scene = scene_with_env(make_map(W, H, et::uniform(W, H, 1.0f)));
    for (const glm::dvec3 N : {glm::dvec3(0, 1, 0), glm::dvec3(0.3, -0.8, 0.52),
                               glm::dvec3(1, 0, 0), glm::dvec3(-0.2, 0.1, -0.97)}) {
        const SurfacePoint p = point_facing(N, N);
        const double sum = et::cosine_sum(p.N, W, H);
        const glm::dvec3 L = radiance(p, scene);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], p.Kd[c] * sum, 1e-12 * sum) << "N " << N.x;
        // The midpoint sum's discretisation error: O((π/H)²); at 64×32 it is below 0.3%.
        EXPECT_NEAR(sum, kPi, 3e-3 * kPi) << "N " << N.x;
    }
}

TEST(EnvironmentLight, CosineSumConvergesToPiAsTheMapGrows) {
    const glm::dvec3 N = glm::normalize(glm::dvec3(0.3, 0.9, -0.3));
    const double coarse = std::abs(et::cosine_sum(N, 16, 8) - kPi);
    const double fine = std::abs(et::cosine_sum(N, 64, 32) - kPi);
    EXPECT_LT(fine, coarse / 4);  // second order: ×4 the resolution, ~1/16 the error
    EXPECT_LT(fine, 3e-3 * kPi);
}

TEST(EnvironmentLight, OneBrightTexelIsTheDirectionalLightOfItsDirection) {
    const int W = 16, H = 8, i = 11, j = 2;
    std::vector<float> rgb(W * H * 3, 0.0f);
    rgb[(j * W + i) * 3 + 0] = 3.0f, rgb[(j * W + i) * 3 + 1] = 2.0f,
                          rgb[(j * W + i) * 3 + 2] = 1.0f;
    const float scale = 1.5f, rotation_deg = 30.0f;
    const glm::dvec3 w = et::omega(i, j, W, H, rotation_deg * kPi / 180);
    for (SpecularModel model : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
        Scene env = scene_with_env(make_map(W, H, rgb), scale, rotation_deg);
        env.specular = model;
        Scene dir;
        dir.specular = model;
        DirectionalLight d;
        d.direction = glm::vec3(-w);
        d.radiance = glm::vec3(glm::dvec3(3, 2, 1) * (scale * et::d_omega(j, W, H)));
        dir.lights.push_back(d);
        const SurfacePoint p =
            point_facing(w + glm::dvec3(0.2, 0.3, 0.1), glm::dvec3(0.1, 1, 0.4), 0.6, 20);
        const glm::dvec3 a = radiance(p, env), b = radiance(p, dir);
        ASSERT_GT(a.r, 0.0);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(a[c], b[c], 1e-6 * b[c]);  // float radiance in Light
    }
}

TEST(EnvironmentBackground, VisibleMapIsBilinearInTheViewDirection) {
    const int W = 8, H = 4;
    std::vector<float> rgb = et::varied(W, H);
    Scene scene = scene_with_env(make_map(W, H, rgb), 2.0f);
    scene.lights[0].as<EnvironmentLight>()->visible = true;
    scene.camera.position = glm::vec3(0);
    scene.camera.look_at = glm::vec3(0, 0, -1);  // the map's centre: u = v = 0.5
    scene.camera.width = scene.camera.height = 3;
    scene.background = glm::vec3(0.25f);
    VisibilityBuffer vis;
    vis.width = vis.height = 3;
    vis.prim.assign(9, VisibilityBuffer::kMiss);
    Image img = shade(scene, vis, 1);
    // Pixel (1, 1) looks down −Z: x = u·W − 0.5 = 3.5, y = v·H − 0.5 = 1.5, the mean of four
    // texels.
    for (int c = 0; c < 3; ++c) {
        const double mean = 0.25 * (rgb[(1 * W + 3) * 3 + c] + rgb[(1 * W + 4) * 3 + c] +
                                    rgb[(2 * W + 3) * 3 + c] + rgb[(2 * W + 4) * 3 + c]);
        EXPECT_NEAR(img.rgb[(1 * 3 + 1) * 3 + c], 2.0 * mean, 1e-6);
    }
    scene.lights[0].as<EnvironmentLight>()->visible = false;
    img = shade(scene, vis, 1);
    EXPECT_EQ(img.rgb[(1 * 3 + 1) * 3], 0.25);
}

TEST(EnvironmentLight, WithoutALoadedMapIsAnInvalidArgument) {
    Scene scene = scene_with_env(nullptr);
    EXPECT_THROW(radiance(point_facing({0, 1, 0}, {0, 1, 0}), scene), std::invalid_argument);
}

}  // namespace
}  // namespace clshade::reference
