// The frame kernel (kernels/shade.cl, shade_frame: resolve and shade fused, resolve W lanes wide
// in float with double-precision fallbacks) against the G-buffer path (resolve kernels in double,
// then shade) and against the reference's own surface points.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <glm/gtc/matrix_transform.hpp>

#include "host/gpu/gbuffer.h"
#include "host/gpu/passes.h"
#include "host/gpu/shader.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

KernelShader& gbuffer_shader() {
    ShaderLayout layout;
    layout.fused = false;
    static KernelShader shader(testing::test_runtime(), layout);
    return shader;
}

double scene_diagonal(const Scene& s) { return glm::length(s.bounds.max - s.bounds.min); }

class FramePathExample : public ::testing::TestWithParam<const char*> {};

// Both paths shade the same points: the images agree far inside the validation tolerance, the
// material AOVs bit for bit, P and N to float rounding.
TEST_P(FramePathExample, AgreesWithTheGBufferPath) {
    Scene s = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/" + GetParam() + ".json",
                         {480, 270});
    VisibilityBuffer vis = rasterize(s);
    ASSERT_TRUE(testing::test_shader().fused());
    ShadedImage f = testing::test_shader().shade(s, vis, true);
    ShadedImage g = gbuffer_shader().shade(s, vis, true);
    ASSERT_EQ(f.covered, g.covered);
    EXPECT_EQ(f.Kd, g.Kd);
    EXPECT_EQ(f.Ks, g.Ks);
    EXPECT_EQ(f.Ka, g.Ka);
    EXPECT_EQ(f.Ns, g.Ns);
    EXPECT_EQ(f.primid, g.primid);
    const double diag = scene_diagonal(s);
    double worst_P = 0, worst_N = 0, worst_rgb = 0, max_rgb = 0;
    for (size_t i = 0; i < f.rgb.size(); ++i) max_rgb = std::max(max_rgb, double(g.rgb[i]));
    for (size_t p = 0; p < f.covered.size(); ++p) {
        if (!f.covered[p]) continue;
        for (int c = 0; c < 3; ++c) {
            const size_t i = p * 3 + c;
            worst_P = std::max(worst_P, std::abs(double(f.P[i]) - g.P[i]) / diag);
            worst_N = std::max(worst_N, double(std::abs(f.N[i] - g.N[i])));
            worst_rgb =
                std::max(worst_rgb, std::abs(double(f.rgb[i]) - g.rgb[i]) /
                                        std::max(double(std::abs(g.rgb[i])), 1e-3 * max_rgb));
        }
    }
    EXPECT_LE(worst_P, 1e-6) << "P differs by more than float rounding";
    EXPECT_LE(worst_N, 1e-5) << "N differs by more than float rounding";
    EXPECT_LE(worst_rgb, 1e-4) << "the two paths' images differ";
}

INSTANTIATE_TEST_SUITE_P(Examples, FramePathExample,
                         ::testing::Values("lecture_spheres", "showroom", "env_sunset_median_cut"));

// Keeps P of the covered pixels of every band (a frame of 16.8 Mpixels holds no image here).
class PositionSink : public ImageSink {
public:
    void write_band(int y0, const ShadedImage& band) override {
        for (int y = 0; y < band.height; ++y)
            for (int x = 0; x < band.width; ++x) {
                const size_t p = size_t(y) * band.width + x;
                if (band.covered[p])
                    P[{x, y0 + y}] = {band.P[p * 3], band.P[p * 3 + 1], band.P[p * 3 + 2]};
            }
    }
    std::map<std::pair<int, int>, glm::vec3> P;
};

// A plane facing the camera (every triangle of it gives the same P: the kernels intersect the
// triangle's plane), framed at W × H.
Scene facing_plane(int W, int H) {
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_grid(s, 1, 1, {-4, -4, 0}, {8, 0, 0}, {0, 8, 0});
    meshes::update_bounds(s);
    s.camera.position = {0.3f, -0.2f, 5};
    s.camera.look_at = {0.3f, -0.2f, 0};
    s.camera.up = {0, 1, 0};
    s.camera.fov_y_deg = 60;
    s.camera.width = W;
    s.camera.height = H;
    return s;
}

// The frame kernel's P at `probes` (the only covered pixels) against the reference's.
void expect_probes_on_their_rays(const Scene& s, const std::vector<std::pair<int, int>>& probes) {
    const int W = s.camera.width, H = s.camera.height;
    VisibilityBuffer vis;
    vis.width = W;
    vis.height = H;
    vis.prim.assign(size_t(W) * H, VisibilityBuffer::kMiss);
    for (auto [x, y] : probes) vis.prim[size_t(y) * W + x] = (x + y) % 2;
    PositionSink sink;
    DeviceScene device(testing::test_runtime(), s);
    testing::test_shader().shade_frame(s, device, device.lights, vis, true, sink);
    ASSERT_EQ(sink.P.size(), probes.size());
    // A pixel is ≥ 8/4100·… ≈ 1e-3 world units here: a point a row or a column off is far
    // outside the tolerance.
    for (auto [x, y] : probes) {
        const reference::SurfacePoint r = reference::surface_point(s, x, y, vis.at(x, y));
        const glm::vec3 k = sink.P.at({x, y});
        EXPECT_NEAR(k.x, r.P.x, 2e-5) << W << " wide, pixel " << x << ", " << y;
        EXPECT_NEAR(k.y, r.P.y, 2e-5) << W << " wide, pixel " << x << ", " << y;
    }
}

// The kernel splits a pixel index into row and column without an integer divide: the float
// quotient, then one step either way. Past 2^24 pixels a float no longer holds every index
// (4100 × 4100, a few pixels covered in the first and last rows: its last columns need the step
// down); at width 41 the quotient of a row's first pixel rounds one row low (the step up).
TEST(FramePath, EveryPixelIndexFindsItsRowAndColumn) {
    {
        Scene s = facing_plane(4100, 4100);
        std::vector<std::pair<int, int>> probes;
        for (int y : {0, 1, 4095, 4097, 4098, 4099})
            for (int x : {0, 1, 2, 1023, 2048, 4098, 4099}) probes.push_back({x, y});
        ASSERT_GT(size_t(4100) * 4100, size_t(1) << 24);
        expect_probes_on_their_rays(s, probes);
    }
    for (int W : {41, 7, 1}) {
        Scene s = facing_plane(W, 16);
        std::vector<std::pair<int, int>> probes;
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < W; ++x) probes.push_back({x, y});
        expect_probes_on_their_rays(s, probes);
    }
}

// The frame kernel's planes, all CLS_PLANE_COUNT of them (FramePass stores them on request), for
// a sphere away from the origin (so P's float residuals are large): hi + lo must be the
// reference's double P and N, as the G-buffer path's are (KernelResolve.GBufferHoldsPAndN…).
TEST(FramePath, PrivatePlanesHoldPAndNToDoublePrecision) {
    KernelShader& sh = testing::test_shader();
    if (!sh.uses_fp64()) GTEST_SKIP() << "the device has no doubles";
    Scene s;
    meshes::ensure_default_material(s);
    meshes::add_uv_sphere(s, 400,
                          glm::translate(glm::mat4(1), {3.3f, 1.7f, -2.1f}) *
                              glm::scale(glm::mat4(1), glm::vec3(0.7f)));
    meshes::update_bounds(s);
    meshes::frame_camera(s, 24, 18);
    VisibilityBuffer vis = rasterize(s);
    std::vector<cl_uint> pixels, prims;
    for (size_t p = 0; p < vis.prim.size(); ++p)
        if (vis.prim[p] != VisibilityBuffer::kMiss) {
            pixels.push_back(cl_uint(p));
            prims.push_back(vis.prim[p]);
        }
    const size_t count = pixels.size(),
                 stride = (count + sh.padding() - 1) / sh.padding() * sh.padding();
    ASSERT_GT(count, 50u);
    ClRuntime& rt = sh.runtime();
    DeviceScene device(rt, s);
    FramePass pass(sh.program(SpecularModel::BlinnPhong), sh.lanes(), sh.local_size());
    cl::Context& ctx = rt.context();
    cl::Buffer pix(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, count * sizeof(cl_uint),
                   pixels.data());
    cl::Buffer prm(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, count * sizeof(cl_uint),
                   prims.data());
    cl::Buffer out(ctx, CL_MEM_WRITE_ONLY, 3 * stride * sizeof(float));
    cl::Buffer planes(ctx, CL_MEM_READ_WRITE, CLS_PLANE_COUNT * stride * sizeof(float));
    pass.run(rt, device, pack_camera(s.camera, vis.width, vis.height), pix, prm, count,
             &device.lights, stride, out, &planes, CLS_PLANE_COUNT);
    std::vector<float> g(CLS_PLANE_COUNT * stride);
    rt.queue().enqueueReadBuffer(planes, CL_TRUE, 0, g.size() * sizeof(float), g.data());
    const GBufferView view{g.data(), stride};
    double worst_split = 0, worst_hi = 0;
    for (size_t i = 0; i < count; ++i) {
        const int x = int(pixels[i] % vis.width), y = int(pixels[i] / vis.width);
        const reference::SurfacePoint ref = reference::surface_point(s, x, y, prims[i]);
        for (int c = 0; c < 3; ++c) {
            const double P = double(view.at(CLS_PLANE_PX + c, i)) + view.at(CLS_PLANE_PX_LO + c, i);
            const double N = double(view.at(CLS_PLANE_NX + c, i)) + view.at(CLS_PLANE_NX_LO + c, i);
            worst_split = std::max({worst_split, std::abs(P - ref.P[c]), std::abs(N - ref.N[c])});
            worst_hi =
                std::max(worst_hi, std::abs(double(view.at(CLS_PLANE_PX + c, i)) - ref.P[c]));
        }
    }
    EXPECT_LT(worst_split, 1e-11) << "hi + lo should be the double value";
    EXPECT_GT(worst_hi, 1e-8) << "premise: the float alone is off by its rounding";
}

// A plane seen almost edge-on, its interpolated normals tilted so that N·V crosses 0 across it:
// the two-sided flip is decided in double for lanes within 1e-4 of the crossing, as the
// reference decides it; both specular models; the GPU layout and a device without doubles too.
TEST(FramePath, FlipNearGrazingFollowsTheReference) {
    Scene s;
    meshes::ensure_default_material(s);
    Material m;
    m.name = "shiny";
    m.Kd = {0.5f, 0.4f, 0.3f};
    m.Ks = {0.8f, 0.8f, 0.8f};
    m.Ns = 200;
    s.materials.push_back(m);
    meshes::add_grid(s, 40, 40, {-2, 0, -2}, {4, 0, 0}, {0, 0, 4});
    // Normals tilted from +Y toward -Z by an angle that grows along X, through the angle
    // (≈ 0.29 rad) where they are perpendicular to the view: N·V changes sign mid-plane.
    s.normals.clear();
    for (size_t v = 0; v < s.positions.size(); ++v) {
        const float a = 0.19f + 0.2f * (s.positions[v].x + 2) / 4;
        s.normals.push_back(glm::normalize(glm::vec3(0, std::cos(a), -std::sin(a))));
    }
    for (Triangle& t : s.triangles) {
        for (int k = 0; k < 3; ++k) t.normal[k] = t.vertex[k];
        t.material = 1;
    }
    PointLight l;
    l.position = {0.5f, 1.5f, 1};
    l.intensity = {10, 10, 10};
    s.lights.push_back(l);
    s.ambient = {0.05f, 0.05f, 0.05f};
    meshes::update_bounds(s);
    meshes::frame_camera(s, 320, 240, 40.0f, {0, 0.3f, 1}, 1.0f);
    VisibilityBuffer vis = rasterize(s);
    size_t flipped = 0, unflipped = 0;  // the reference's own decisions: both must occur
    for (int y = 0; y < vis.height; ++y)
        for (int x = 0; x < vis.width; ++x)
            if (vis.at(x, y) != VisibilityBuffer::kMiss)
                ++(reference::surface_point(s, x, y, vis.at(x, y)).N.y < 0 ? flipped : unflipped);
    ASSERT_GT(flipped, 100u);
    ASSERT_GT(unflipped, 100u);
    for (int variant = 0; variant < 3; ++variant) {
        ShaderLayout layout;
        if (variant == 1) layout.lanes = 1, layout.local = 64;
        if (variant == 2) layout.fp64 = false;
        KernelShader sh(testing::test_runtime(), layout);
        for (SpecularModel model : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
            s.specular = model;
            ValidationMetrics mt = compare_images(sh.shade(s, vis), reference::shade(s, vis), 1e-3);
            ASSERT_GT(mt.covered, mt.pixels / 10);
            EXPECT_TRUE(mt.pass) << "variant " << variant << ": max rel " << mt.max_rel_err
                                 << " at [" << mt.worst_x << ", " << mt.worst_y << "], "
                                 << mt.failing_pixels << " failing";
        }
    }
}

}  // namespace
}  // namespace clshade
