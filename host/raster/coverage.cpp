#include "host/raster/coverage.h"

#include <cmath>

#include "reference/texture.h"

namespace clshade {

AlphaCutout::AlphaCutout(const Scene& scene, const CameraFrame& frame, double ortho_scale)
    : AlphaCutout(scene, frame) {
    ortho_scale_ = ortho_scale;
}

AlphaCutout::AlphaCutout(const Scene& scene, const CameraFrame& frame)
    : scene_(scene), frame_(frame) {
    std::vector<std::uint8_t> by_material(scene.materials.size(), 0);
    bool some = false;
    for (size_t m = 0; m < scene.materials.size(); ++m)
        some |= (by_material[m] = scene.materials[m].map_d.present() ? 1 : 0) != 0;
    if (!some) return;
    tested_.assign(scene.triangles.size(), 0);
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
        const Triangle& tri = scene.triangles[t];
        tested_[t] =
            tri.textured() && tri.material < by_material.size() && by_material[tri.material];
        any_ |= tested_[t] != 0;
    }
}

namespace {

// Barycentrics (b1, b2) where the ray from `eye` along `dir` meets the plane of the triangle;
// false where it is parallel (|cos| ≤ 1e-6) or meets it behind the eye.
bool plane_hit(const glm::dvec3& eye, const glm::dvec3& dir, const glm::dvec3& p0,
               const glm::dvec3& e1, const glm::dvec3& e2, glm::dvec2& b) {
    const glm::dvec3 n = glm::cross(e1, e2);
    const double nn = glm::dot(n, n), denom = glm::dot(n, dir);
    if (!(std::abs(denom) > 1e-6 * std::sqrt(nn))) return false;
    const double t = glm::dot(n, p0 - eye) / denom;
    if (!(t > 0.0) || !std::isfinite(t)) return false;
    const glm::dvec3 w = eye + t * dir - p0;
    b = {glm::dot(glm::cross(w, e2), n) / nn, glm::dot(glm::cross(e1, w), n) / nn};
    return std::isfinite(b.x) && std::isfinite(b.y);
}

}  // namespace

bool AlphaCutout::keeps(std::uint32_t prim, int x, int y) const {
    const Triangle& tri = scene_.triangles[prim];
    const Material& m = scene_.materials[tri.material];
    const glm::dvec3 p0(scene_.positions[tri.vertex[0]]);
    const glm::dvec3 e1 = glm::dvec3(scene_.positions[tri.vertex[1]]) - p0;
    const glm::dvec3 e2 = glm::dvec3(scene_.positions[tri.vertex[2]]) - p0;
    glm::dvec2 t[3];
    for (int k = 0; k < 3; ++k) t[k] = glm::dvec2(scene_.texcoords[tri.texcoord[k]]);
    auto uv_at = [&](const glm::dvec2& b) {
        return (1.0 - b.x - b.y) * t[0] + b.x * t[1] + b.y * t[2];
    };
    // The ray through the pixel position (px, py) meeting the triangle's plane.
    auto hit = [&](double px, double py, glm::dvec2& b) {
        if (ortho_scale_ > 0.0) {
            const glm::dvec3 origin = frame_.eye +
                                      ((px - 0.5 * frame_.width) / ortho_scale_) * frame_.right +
                                      ((0.5 * frame_.height - py) / ortho_scale_) * frame_.up;
            return plane_hit(origin, frame_.forward, p0, e1, e2, b);
        }
        return plane_hit(frame_.eye, frame_.ray_direction(px, py), p0, e1, e2, b);
    };
    glm::dvec2 bc, bx, by;
    reference::Footprint fp;
    if (!hit(x + 0.5, y + 0.5, bc))
        bc = glm::dvec2(1.0 / 3.0);  // the pixel's ray misses the plane: the centroid, unbounded
    else
        fp.bounded = hit(x + 1.5, y + 0.5, bx) && hit(x + 0.5, y + 1.5, by);
    fp.uv = uv_at(bc);
    if (fp.bounded) {
        fp.duv_dx = uv_at(bx) - fp.uv;
        fp.duv_dy = uv_at(by) - fp.uv;
    }
    const double alpha = reference::sample_texture(*scene_.textures[size_t(m.map_d.texture)],
                                                   m.map_d, fp, scene_.texture_filter)
                             .x;
    return double(m.d) * alpha >= 0.5;
}

}  // namespace clshade
