// clshade — the reference's texture maps (SPEC §3.6), in double precision, written from the SPEC
// and docs/textures.md, not from kernels/texture.cl. It reads the same MIP pyramid (shared data:
// loaders/texture.h) and filters it with its own lookup.
//
// The lookup, as docs/textures.md states it:
//   (s, t) = (su·u + ou, sv·v + ov)  (-s, -o); texel (i, j) of a W × H level has its centre at
//   s = (i + ½)/W, t = 1 − (j + ½)/H (SPEC §3.6: u·W is a column, (1 − v)·H a row).
//   bilinear: the 4 texels around (s, t), wrapped (repeat) or clamped to the edge (-clamp on).
//   trilinear: ρ = the footprint's largest component in level-0 texels, max(|∂s/∂x|·W,
//   |∂s/∂y|·W, |∂t/∂x|·H, |∂t/∂y|·H); λ = f + ρ/2^f − 1, f = ⌊log2 ρ⌋ (log2 linear between
//   powers of two), clamped to [0, levels − 1] (an unbounded footprint: levels − 1); the levels
//   ⌊λ⌋ and ⌊λ⌋ + 1 blended by λ − ⌊λ⌋.
//   anisotropic: N = min(16, ⌈major/minor⌉) (16 for minor = 0) trilinear probes with ρ = major/N
//   at (s, t) + ((k + ½)/N − ½)·(major axis), k = 0 … N − 1, averaged.
#include "reference/texture.h"

#include <algorithm>
#include <cmath>

#include "loaders/texture.h"
#include "reference/model.h"

namespace clshade::reference {

namespace {

long long wrap_index(long long i, long long n, bool clamp_edges) {
    if (clamp_edges) return std::min(std::max(i, 0LL), n - 1);
    const long long r = i % n;
    return r < 0 ? r + n : r;
}

glm::dvec4 texel(const TextureLevel& L, long long i, long long j, bool clamp_edges) {
    const long long x = wrap_index(i, L.width, clamp_edges);
    const long long y = wrap_index(j, L.height, clamp_edges);
    const float* p = &L.rgba[static_cast<size_t>((y * L.width + x) * 4)];
    return {p[0], p[1], p[2], p[3]};
}

glm::dvec4 bilinear(const TextureLevel& L, double s, double t, bool clamp_edges) {
    // Continuous texel coordinates with texel centres at integers.
    double x = s * L.width - 0.5, y = (1.0 - t) * L.height - 0.5;
    if (clamp_edges) {  // beyond a texel past the edge every tap is an edge texel anyway
        x = std::min(std::max(x, -2.0), L.width + 1.0);
        y = std::min(std::max(y, -2.0), L.height + 1.0);
    } else {  // whole periods change nothing: keep the indices small
        x -= L.width * std::floor(x / L.width);
        y -= L.height * std::floor(y / L.height);
    }
    const double xf = std::floor(x), yf = std::floor(y);
    const double ax = x - xf, ay = y - yf;
    const long long i = static_cast<long long>(xf), j = static_cast<long long>(yf);
    const glm::dvec4 top =
        (1.0 - ax) * texel(L, i, j, clamp_edges) + ax * texel(L, i + 1, j, clamp_edges);
    const glm::dvec4 bottom =
        (1.0 - ax) * texel(L, i, j + 1, clamp_edges) + ax * texel(L, i + 1, j + 1, clamp_edges);
    return (1.0 - ay) * top + ay * bottom;
}

glm::dvec4 trilinear(const Texture& tex, double s, double t, double rho, bool clamp_edges) {
    const double last = static_cast<double>(tex.levels.size() - 1);
    double lambda;
    if (!std::isfinite(rho))
        lambda = last;
    else if (rho < 1.0)
        lambda = 0.0;
    else {
        const int f = std::ilogb(rho);  // ⌊log2 ρ⌋, exact
        lambda = std::min(f + std::ldexp(rho, -f) - 1.0, last);
    }
    const size_t lo = static_cast<size_t>(std::floor(lambda));
    const double f = lambda - static_cast<double>(lo);
    const glm::dvec4 a = bilinear(tex.levels[lo], s, t, clamp_edges);
    if (f == 0.0) return a;
    return (1.0 - f) * a + f * bilinear(tex.levels[lo + 1], s, t, clamp_edges);
}

// Where the ray meets the plane of (p0, p0 + e1, p0 + e2), as barycentrics (b1, b2) of
// p0 + b1·e1 + b2·e2; false where the ray is parallel to the plane (|cos| ≤ 1e-6) or meets it
// behind the eye.
bool plane_hit(const Ray& ray, const glm::dvec3& p0, const glm::dvec3& e1, const glm::dvec3& e2,
               glm::dvec2& b) {
    const glm::dvec3 n = glm::cross(e1, e2);
    const double nn = glm::dot(n, n);
    const double denom = glm::dot(n, ray.dir);
    if (!(std::abs(denom) > 1e-6 * std::sqrt(nn))) return false;
    const double t = glm::dot(n, p0 - ray.origin) / denom;
    if (!(t > 0.0) || !std::isfinite(t)) return false;
    const glm::dvec3 w = ray.origin + t * ray.dir - p0;
    b = glm::dvec2(glm::dot(glm::cross(w, e2), n) / nn, glm::dot(glm::cross(e1, w), n) / nn);
    return std::isfinite(b.x) && std::isfinite(b.y);
}

}  // namespace

Footprint pixel_footprint(const Scene& scene, int x, int y, const Triangle& tri,
                          const glm::dvec3& b) {
    Footprint fp;
    glm::dvec2 t[3];
    for (int k = 0; k < 3; ++k) t[k] = glm::dvec2(scene.texcoords.at(tri.texcoord[k]));
    fp.uv = b[0] * t[0] + b[1] * t[1] + b[2] * t[2];
    const glm::dvec3 p0 = d3(scene.positions.at(tri.vertex[0]));
    const glm::dvec3 e1 = d3(scene.positions.at(tri.vertex[1])) - p0;
    const glm::dvec3 e2 = d3(scene.positions.at(tri.vertex[2])) - p0;
    glm::dvec2 bc, bx, by;
    fp.bounded = plane_hit(camera_ray(scene.camera, x, y), p0, e1, e2, bc) &&
                 plane_hit(camera_ray(scene.camera, x + 1, y), p0, e1, e2, bx) &&
                 plane_hit(camera_ray(scene.camera, x, y + 1), p0, e1, e2, by);
    if (!fp.bounded) return fp;
    auto uv_at = [&](const glm::dvec2& q) {
        return (1.0 - q.x - q.y) * t[0] + q.x * t[1] + q.y * t[2];
    };
    fp.duv_dx = uv_at(bx) - uv_at(bc);
    fp.duv_dy = uv_at(by) - uv_at(bc);
    fp.dp_dx = (bx.x - bc.x) * e1 + (bx.y - bc.y) * e2;
    fp.dp_dy = (by.x - bc.x) * e1 + (by.y - bc.y) * e2;
    return fp;
}

glm::dvec4 sample_texture(const Texture& tex, const TextureMap& map, const Footprint& fp,
                          TextureFilter filter) {
    const double su = map.scale.x, sv = map.scale.y;
    const double s = su * fp.uv.x + map.offset.x, t = sv * fp.uv.y + map.offset.y;
    const double W = tex.levels[0].width, H = tex.levels[0].height;
    // The footprint's axes in level-0 texels (the sign of the row axis does not matter here).
    const glm::dvec2 ax(su * fp.duv_dx.x, sv * fp.duv_dx.y), ay(su * fp.duv_dy.x, sv * fp.duv_dy.y);
    const double lx = std::hypot(ax.x * W, ax.y * H), ly = std::hypot(ay.x * W, ay.y * H);
    if (!fp.bounded || !std::isfinite(lx) || !std::isfinite(ly))
        return trilinear(tex, s, t, HUGE_VAL, map.clamp);
    if (filter == TextureFilter::Trilinear)
        return trilinear(tex, s, t,
                         std::max({std::abs(ax.x) * W, std::abs(ay.x) * W, std::abs(ax.y) * H,
                                   std::abs(ay.y) * H}),
                         map.clamp);
    const double major = std::max(lx, ly), minor = std::min(lx, ly);
    const glm::dvec2 axis = lx >= ly ? ax : ay;
    int n = 16;
    if (minor > 0.0 && major / minor < 16.0)
        n = std::max(1, static_cast<int>(std::ceil(major / minor)));
    glm::dvec4 sum(0.0);
    for (int k = 0; k < n; ++k) {
        const double o = (k + 0.5) / n - 0.5;
        sum += trilinear(tex, s + o * axis.x, t + o * axis.y, major / n, map.clamp);
    }
    return sum / static_cast<double>(n);
}

namespace {

// The tangent-space normal map (docs/textures.md): the texel c decoded as n = 2c − 1 (linear), its
// tangent components times -bm; the frame: T = dP/du with its part along N removed, unit; B = N×T
// or its opposite, whichever lies on dP/dv's side (a mirrored UV layout flips it); the result
// n.x·T + n.y·B + n.z·N, unit. dP/du and dP/dv solve the triangle's edges against its UV edges:
// [e1 e2] = [dP/du dP/dv] · [Δuv1 Δuv2].
glm::dvec3 apply_normal_map(const Scene& scene, const Triangle& tri, const TextureMap& map,
                            const Footprint& fp, TextureFilter filter, const glm::dvec3& N) {
    glm::dvec3 p[3];
    glm::dvec2 t[3];
    for (int k = 0; k < 3; ++k) {
        p[k] = d3(scene.positions.at(tri.vertex[k]));
        t[k] = glm::dvec2(scene.texcoords.at(tri.texcoord[k]));
    }
    const glm::dmat2 duv(t[1] - t[0], t[2] - t[0]);  // columns Δuv1, Δuv2
    const double area = glm::determinant(duv);
    if (area == 0.0 || !std::isfinite(area)) return N;  // no tangent frame
    const glm::dmat2 inv = glm::inverse(duv);
    // [dP/du dP/dv] = [e1 e2] · duv⁻¹, column by column.
    const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec3 dpdu = inv[0][0] * e1 + inv[0][1] * e2;
    const glm::dvec3 dpdv = inv[1][0] * e1 + inv[1][1] * e2;
    const glm::dvec3 along = dpdu - glm::dot(N, dpdu) * N;
    if (!(glm::length(along) > 1e-6 * glm::length(dpdu))) return N;  // dP/du along N
    const glm::dvec3 T = glm::normalize(along);
    const glm::dvec3 NxT = glm::cross(N, T);
    const glm::dvec3 B = glm::dot(NxT, dpdv) >= 0.0 ? NxT : -NxT;
    const glm::dvec4 c =
        sample_texture(*scene.textures.at(static_cast<size_t>(map.texture)), map, fp, filter);
    const double bm = map.bm;
    const glm::dvec3 n =
        bm * (2.0 * c.x - 1.0) * T + bm * (2.0 * c.y - 1.0) * B + (2.0 * c.z - 1.0) * N;
    const double len = glm::length(n);
    return len > 0.0 && std::isfinite(len) ? n / len : N;
}

// The bump map (docs/textures.md): the surface moved by bm·h along N. From the heights at the
// pixel's point and at its neighbours' points on the plane (all filtered over the pixel's
// footprint) the height's gradient G in N's tangent plane is the vector there whose dot
// products with dP/dx and dP/dy are the height differences: G = α·X + β·Y with X, Y those two
// steps with their N parts removed, (α, β) from the 2×2 Gram system. N' = unit(N − bm·G).
glm::dvec3 apply_bump_map(const Scene& scene, const TextureMap& map, const Footprint& fp,
                          TextureFilter filter, const glm::dvec3& N) {
    if (!fp.bounded) return N;
    const Texture& tex = *scene.textures.at(static_cast<size_t>(map.texture));
    auto height = [&](const glm::dvec2& uv) {
        Footprint moved = fp;
        moved.uv = uv;
        return sample_texture(tex, map, moved, filter).x;
    };
    const double h = height(fp.uv);
    const double dhx = height(fp.uv + fp.duv_dx) - h;
    const double dhy = height(fp.uv + fp.duv_dy) - h;
    const glm::dvec3 X = fp.dp_dx - glm::dot(N, fp.dp_dx) * N;
    const glm::dvec3 Y = fp.dp_dy - glm::dot(N, fp.dp_dy) * N;
    const double xx = glm::dot(X, X), xy = glm::dot(X, Y), yy = glm::dot(Y, Y);
    const double gram = xx * yy - xy * xy;
    if (!(gram > 0.0) || !std::isfinite(gram)) return N;
    const double alpha = (yy * dhx - xy * dhy) / gram;
    const double beta = (xx * dhy - xy * dhx) / gram;
    const glm::dvec3 n = N - static_cast<double>(map.bm) * (alpha * X + beta * Y);
    const double len = glm::length(n);
    return len > 0.0 && std::isfinite(len) ? n / len : N;
}

}  // namespace

glm::dvec3 perturbed_normal(const Scene& scene, const Triangle& tri, const Material& m,
                            const Footprint& fp, const glm::dvec3& N) {
    glm::dvec3 n = N;
    if (m.map_norm.present())
        n = apply_normal_map(scene, tri, m.map_norm, fp, scene.texture_filter, n);
    if (m.map_bump.present()) n = apply_bump_map(scene, m.map_bump, fp, scene.texture_filter, n);
    return n;
}

}  // namespace clshade::reference
