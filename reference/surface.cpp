// clshade — the reference's surface point (SPEC §1, §3.1): its own camera ray, ray–triangle
// intersection and normal interpolation, in double precision.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/math.h"
#include "reference/model.h"
#include "reference/texture.h"

namespace clshade::reference {

// ---------------------------------------------------------------------------------------------
// Camera ray (SPEC §1): pinhole, vertical field of view fov_y_deg, aspect width/height, pixel
// (0,0) top-left with y down, ray through the pixel centre (x+0.5, y+0.5), right-handed world,
// `up` a hint (only its component perpendicular to the view direction matters).
Ray camera_ray(const Camera& cam, int x, int y) {
    const glm::dvec3 eye = d3(cam.position);
    const glm::dvec3 forward = glm::normalize(d3(cam.look_at) - eye);
    glm::dvec3 right = glm::cross(forward, d3(cam.up));
    if (glm::length(right) < 1e-12) {
        // SPEC is silent on an up hint parallel to the view: pick another hint (see file header).
        const glm::dvec3 alt =
            std::abs(forward.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
        right = glm::cross(forward, alt);
    }
    right = glm::normalize(right);
    const glm::dvec3 up = glm::cross(right, forward);  // unit: right ⟂ forward, both unit

    const double tan_half = std::tan(radians(cam.fov_y_deg) * 0.5);
    const double aspect = static_cast<double>(cam.width) / static_cast<double>(cam.height);
    // Normalised device coordinates of the pixel centre: sx in [-1, 1] left to right, sy in
    // [-1, 1] bottom to top (image y grows down, so it is negated).
    const double sx = 2.0 * (x + 0.5) / cam.width - 1.0;
    const double sy = 1.0 - 2.0 * (y + 0.5) / cam.height;
    const glm::dvec3 dir = forward + (sx * aspect * tan_half) * right + (sy * tan_half) * up;
    return {eye, glm::normalize(dir)};
}

namespace {

// ---------------------------------------------------------------------------------------------
// Ray–triangle intersection (Möller & Trumbore 1997), returning barycentrics (b0, b1, b2) of the
// hit with P = b0·p0 + b1·p1 + b2·p2. The triangle is known to be the visible one (the visibility
// buffer says so), so a rounding-margin miss still yields the plane intersection.

glm::dvec3 hit_barycentrics(const Ray& ray, const glm::dvec3& p0, const glm::dvec3& p1,
                            const glm::dvec3& p2) {
    const glm::dvec3 centroid_b(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec3 n = glm::cross(e1, e2);
    const double n_len = glm::length(n);
    const double scale = std::max({glm::length(e1), glm::length(e2), 1e-300});
    if (!(n_len > 1e-14 * scale * scale)) return centroid_b;  // degenerate triangle

    const glm::dvec3 pvec = glm::cross(ray.dir, e2);
    const double det = glm::dot(e1, pvec);
    // Ray parallel to the plane (|cos| between ray and normal below 1e-6): no usable plane hit.
    if (!(std::abs(det) > 1e-6 * n_len)) return centroid_b;
    const double inv_det = 1.0 / det;
    const glm::dvec3 tvec = ray.origin - p0;
    const double u = glm::dot(tvec, pvec) * inv_det;
    const glm::dvec3 qvec = glm::cross(tvec, e1);
    const double v = glm::dot(ray.dir, qvec) * inv_det;
    const double t = glm::dot(e2, qvec) * inv_det;
    if (!std::isfinite(u) || !std::isfinite(v) || !std::isfinite(t) || !(t > 0.0))
        return centroid_b;
    // Inside, or a rounding-margin miss: the plane intersection, barycentrics as they are.
    return {1.0 - u - v, u, v};
}

}  // namespace

// SPEC §3.1.
SurfacePoint surface_point(const Scene& scene, int x, int y, std::uint32_t prim) {
    if (prim >= scene.triangles.size())
        throw std::out_of_range("reference: triangle index " + std::to_string(prim) +
                                " out of range (scene has " +
                                std::to_string(scene.triangles.size()) + ")");
    const Triangle& tri = scene.triangles[prim];
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = d3(scene.positions.at(tri.vertex[k]));

    const Ray ray = camera_ray(scene.camera, x, y);
    const glm::dvec3 b = hit_barycentrics(ray, p[0], p[1], p[2]);

    SurfacePoint s;
    s.P = b[0] * p[0] + b[1] * p[1] + b[2] * p[2];
    glm::dvec3 toward_eye = ray.origin - s.P;
    const double eye_dist = glm::length(toward_eye);
    s.V = eye_dist > 0.0 ? toward_eye / eye_dist : -ray.dir;

    // Interpolated vertex normal, normalised; a face without `vn` uses its geometric normal.
    glm::dvec3 N(0.0);
    const bool has_normals = tri.normal[0] != Triangle::kNoNormal &&
                             tri.normal[1] != Triangle::kNoNormal &&
                             tri.normal[2] != Triangle::kNoNormal;
    if (has_normals) {
        for (int k = 0; k < 3; ++k) N += b[k] * d3(scene.normals.at(tri.normal[k]));
    }
    if (!(glm::length(N) > 1e-12)) N = glm::cross(p[1] - p[0], p[2] - p[0]);  // geometric
    const double n_len = glm::length(N);
    N = (n_len > 0.0 && std::isfinite(n_len)) ? N / n_len : s.V;  // degenerate: face the eye
    // Two-sided shading: decided by this N; a normal or bump map's N (below) turns with it.
    const double side = glm::dot(N, s.V) < 0.0 ? -1.0 : 1.0;
    s.N = side * N;

    const Material defaults;
    const Material& m =
        scene.materials.empty() && tri.material == 0 ? defaults : scene.materials.at(tri.material);
    s.Ka = d3(m.Ka);
    s.Kd = d3(m.Kd);
    s.Ks = d3(m.Ks);
    s.Ke = d3(m.Ke);
    s.Ns = m.Ns;
    s.illum = m.illum;

    // Texture maps (SPEC §3.6): filtered over the pixel's exact footprint.
    if (tri.textured()) {
        const Footprint fp = pixel_footprint(scene, x, y, tri, b);
        s.uv = fp.uv;
        auto sample = [&](const TextureMap& map) {
            return sample_texture(*scene.textures.at(static_cast<size_t>(map.texture)), map, fp,
                                  scene.texture_filter);
        };
        if (m.map_Ka.present()) s.Ka *= glm::dvec3(sample(m.map_Ka));
        if (m.map_Kd.present()) s.Kd *= glm::dvec3(sample(m.map_Kd));
        if (m.map_Ks.present()) s.Ks *= glm::dvec3(sample(m.map_Ks));
        if (m.map_Ns.present()) s.Ns *= sample(m.map_Ns).x;
        if (m.map_norm.present() || m.map_bump.present())
            s.N = side * perturbed_normal(scene, tri, m, fp, N);
    }
    return s;
}

}  // namespace clshade::reference
