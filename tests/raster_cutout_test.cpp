// map_d (SPEC §3.6): the alpha cut-out is decided in the rasterizer, so the visibility buffer
// holds what shows through the holes, for the camera's frame and for any other frame (a
// shadow-map view) alike.
#include <gtest/gtest.h>

#include <cmath>

#include "host/raster/coverage.h"
#include "host/raster/raster.h"
#include "tests/support/meshes.h"

namespace clshade {
namespace {

// Two quads facing the camera: the front one (triangles 0, 1) at z = 0 with a map_d whose left
// half is 0 and right half 1; the back one (triangles 2, 3) at z = −1, larger, untextured.
Scene two_quads(float d) {
    Scene s;
    s.camera.position = {0, 0, 4};
    s.camera.look_at = {0, 0, 0};
    s.camera.fov_y_deg = 40;
    s.camera.width = 64;
    s.camera.height = 48;
    s.materials = {Material{}};
    const std::uint32_t cut = meshes::add_half_cut_material(s, d);
    meshes::add_quad(s, {{{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}}, cut, true);
    meshes::add_quad(s, {{{-3, -3, -1}, {3, -3, -1}, {3, 3, -1}, {-3, 3, -1}}}, 0, false);
    return s;
}

// Counts, over the rows through the middle, the pixels of the front quad's left and right halves
// that show the front quad.
void count_front(const VisibilityBuffer& vb, int& left, int& right, int& back) {
    left = right = back = 0;
    for (int y = 20; y < 28; ++y)
        for (int x = 0; x < vb.width; ++x) {
            const std::uint32_t p = vb.prim[size_t(y) * vb.width + x];
            if (p <= 1) (x < vb.width / 2 ? left : right) += 1;
            if (p == 2 || p == 3) ++back;
        }
}

TEST(RasterCutout, PixelsWhereDTimesAlphaIsBelowOneHalfShowWhatIsBehind) {
    const Scene s = two_quads(1.0f);
    const VisibilityBuffer vb = rasterize(s);
    int left, right, back;
    count_front(vb, left, right, back);
    EXPECT_EQ(left, 0) << "the transparent half is cut out";
    EXPECT_GT(right, 8 * 10);
    EXPECT_GT(back, 8 * 30) << "the back quad shows through the hole";
    // d = 0.4: d × 1 < 0.5 everywhere, so the whole quad is cut out.
    count_front(rasterize(two_quads(0.4f)), left, right, back);
    EXPECT_EQ(left + right, 0);
    // Without the map the quad is whole.
    Scene whole = two_quads(1.0f);
    whole.materials[1].map_d.texture = -1;
    count_front(rasterize(whole), left, right, back);
    EXPECT_GT(left, 8 * 10);
}

// The same holes from another frame (as a shadow-map pass rasterizes): the default builds the
// cut-out for the frame it is given, and an explicit AlphaCutout for that frame agrees.
TEST(RasterCutout, AnyFrameGetsTheSameHoles) {
    const Scene s = two_quads(1.0f);
    Camera side = s.camera;
    side.position = {1.5f, 0.5f, 3.5f};
    const CameraFrame f = make_camera_frame(side);
    const VisibilityBuffer a = rasterize(s, f);
    RasterOptions o;
    const AlphaCutout cut(s, f);
    o.coverage = &cut;
    const VisibilityBuffer b = rasterize(s, f, o);
    EXPECT_EQ(a.prim, b.prim);
    // Every pixel showing the front quad sees its opaque half: world x > 0.
    size_t front = 0;
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const std::uint32_t p = a.prim[size_t(y) * f.width + x];
            if (p > 1) continue;
            ++front;
            const glm::dvec3 d = f.ray_direction(x + 0.5, y + 0.5);
            const double t = -f.eye.z / d.z;  // the plane z = 0
            EXPECT_GT(f.eye.x + t * d.x, -1e-9) << x << ", " << y;
        }
    EXPECT_GT(front, 100u);
}

// An orthographic depth pass (a directional or median-cut light's shadow map) sees the same
// holes: along −z, the texels over the front quad's transparent half hold the back quad's depth,
// those over its opaque half the front quad's; without the map both halves are the front's.
TEST(RasterCutout, AnOrthographicDepthPassSeesTheHoles) {
    DepthView v;
    v.orthographic = true;
    v.eye = {0, 0, 4};
    v.forward = {0, 0, -1};
    v.right = {1, 0, 0};
    v.up = {0, 1, 0};
    v.resolution = 64;
    v.scale = 8.0;  // texel x ↔ world x = (x + 0.5 − 32)/8: [−4, 4] across
    v.range = 10.0;
    auto depth_at = [&](const std::vector<float>& d, double wx, double wy) {
        const int x = int(std::floor(wx * v.scale + 32)), y = int(std::floor(32 - wy * v.scale));
        return d[size_t(y) * 64 + x];
    };
    const std::vector<float> cut = rasterize_depth(two_quads(1.0f), v);
    const float back = depth_at(cut, 2.0, 0.1), front_opaque = depth_at(cut, 0.5, 0.1);
    ASSERT_NE(back, kDepthEmpty);
    EXPECT_LT(front_opaque, back);
    size_t holes = 0, opaque = 0;
    for (double wx = -0.9; wx < 0.9; wx += 0.125)
        for (double wy = -0.9; wy < 0.9; wy += 0.125) {
            if (std::abs(wx) < 0.1) continue;  // the edge of the cut
            const float d = depth_at(cut, wx, wy);
            if (wx < 0) {
                EXPECT_EQ(d, back) << wx << ", " << wy << ": the hole shows the back quad";
                ++holes;
            } else {
                EXPECT_EQ(d, front_opaque) << wx << ", " << wy;
                ++opaque;
            }
        }
    EXPECT_GT(holes, 80u);
    EXPECT_GT(opaque, 80u);
    Scene whole = two_quads(1.0f);
    whole.materials[1].map_d.texture = -1;
    EXPECT_EQ(depth_at(rasterize_depth(whole, v), -0.5, 0.1), front_opaque);
}

}  // namespace
}  // namespace clshade
