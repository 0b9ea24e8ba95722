// clshade — what the camera sees of visible environment lights where no geometry covers a pixel
// (docs/environment.md): the map bilinearly interpolated in the view direction, times scale.
#include "host/gpu/environment.h"

#include <algorithm>
#include <cmath>

#include "common/math.h"
#include "loaders/camera.h"
#include "loaders/environment.h"

namespace clshade {

namespace {

// Bilinear lookup of the map in direction d (docs/environment.md): texel centres at
// ((i+0.5)/W, (j+0.5)/H); longitude wraps, latitude clamps at the poles.
glm::dvec3 lookup(const EnvironmentMap& map, double rotation, const glm::dvec3& d) {
    const int W = map.width, H = map.height;
    const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
    double u = (std::atan2(d.x, -d.z) - rotation) / (2.0 * kPi) + 0.5;
    u -= std::floor(u);
    const double x = u * W - 0.5, y = theta / kPi * H - 0.5;
    const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
    const double fx = x - xi, fy = y - yi;
    const int i0 = (xi % W + W) % W, i1 = (i0 + 1) % W;
    const int j0 = std::clamp(yi, 0, H - 1), j1 = std::clamp(yi + 1, 0, H - 1);
    glm::dvec3 out(0.0);
    for (int c = 0; c < 3; ++c) {
        const double top = map.texel(i0, j0)[c] * (1 - fx) + map.texel(i1, j0)[c] * fx;
        const double bottom = map.texel(i0, j1)[c] * (1 - fx) + map.texel(i1, j1)[c] * fx;
        out[c] = top * (1 - fy) + bottom * fy;
    }
    return out;
}

}  // namespace

void fill_environment_background(const Scene& scene, int width, int rows,
                                 const unsigned char* covered, float* rgb, int y0) {
    std::vector<const EnvironmentLight*> visible;
    for (const Light& light : scene.lights)
        if (const auto* l = light.as<EnvironmentLight>(); l && l->visible && l->map)
            visible.push_back(l);
    if (visible.empty()) return;
    const CameraFrame cf = make_camera_frame(scene.camera);
    for (int y = 0; y < rows; ++y)
        for (int x = 0; x < width; ++x) {
            const size_t p = static_cast<size_t>(y) * static_cast<size_t>(width) + size_t(x);
            if (covered[p]) continue;
            const glm::dvec3 d = cf.ray_direction(x + 0.5, y0 + y + 0.5);
            glm::dvec3 L(0.0);
            for (const EnvironmentLight* l : visible)
                L += double(l->scale) * lookup(*l->map, glm::radians(double(l->rotation_deg)), d);
            for (int c = 0; c < 3; ++c) rgb[p * 3 + c] = static_cast<float>(L[c]);
        }
}

}  // namespace clshade
