// clshade — shadows in the reference (SPEC §3.5), double precision: the exact visibility with
// Embree occlusion rays, and the shadow-map lookup written from docs/shadows.md (not from
// kernels/shadow.h). The maps themselves are data, shared with the kernels.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "reference/model.h"
#include "reference/reference.h"
#include "reference/texture.h"

namespace clshade::reference {

namespace {

// The triangles whose material's map_d decides, hit by hit, whether a ray meets them.
struct CutOuts {
    const Scene* scene = nullptr;
    std::vector<std::uint8_t> tested;  // per triangle: has `vt` and its material a map_d
};

// Whether the surface of cut-out triangle `prim` is there at barycentrics (u, v) (Embree's: the
// point (1 − u − v)·p0 + u·p1 + v·p2): d × alpha ≥ 0.5 with alpha at the point itself (a ray has
// no footprint: level 0, bilinear), as SPEC §3.6 cuts the camera's pixels.
bool surface_there(const Scene& scene, std::uint32_t prim, double u, double v) {
    const Triangle& tri = scene.triangles[prim];
    const Material& m = scene.materials[tri.material];
    Footprint fp;
    fp.uv = (1.0 - u - v) * glm::dvec2(scene.texcoords[tri.texcoord[0]]) +
            u * glm::dvec2(scene.texcoords[tri.texcoord[1]]) +
            v * glm::dvec2(scene.texcoords[tri.texcoord[2]]);
    fp.bounded = true;  // derivatives 0: the finest level
    const double alpha =
        sample_texture(*scene.textures[size_t(m.map_d.texture)], m.map_d, fp, scene.texture_filter)
            .x;
    return double(m.d) * alpha >= 0.5;
}

// Embree's occlusion filter: a hit on a cut-out triangle where its surface is cut away does not
// count, and the ray goes on.
void occlusion_filter(const RTCFilterFunctionNArguments* args) {
    const auto* cut = static_cast<const CutOuts*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        if (prim >= cut->tested.size() || !cut->tested[prim]) continue;
        if (!surface_there(*cut->scene, prim, RTCHitN_u(args->hit, args->N, i),
                           RTCHitN_v(args->hit, args->N, i)))
            args->valid[i] = 0;
    }
}

}  // namespace

struct ExactVisibility::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    double epsilon = 0.0;  // 1e-4 × the bounding-box diagonal (SPEC §3.5)
    CutOuts cut;           // SPEC §3.6's map_d, for the occlusion filter
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
};

ExactVisibility::ExactVisibility(const Scene& scene) : impl_(std::make_unique<Impl>()) {
    impl_->device = rtcNewDevice(nullptr);
    if (!impl_->device) throw std::runtime_error("Embree: rtcNewDevice failed");
    impl_->scene = rtcNewScene(impl_->device);
    const size_t nv = scene.positions.size(), nt = scene.triangles.size();
    if (nv > 0 && nt > 0) {
        RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
        auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
        if (!v || !idx) throw std::runtime_error("Embree: rtcSetNewGeometryBuffer failed");
        for (size_t i = 0; i < nv; ++i)
            for (int c = 0; c < 3; ++c) v[3 * i + c] = scene.positions[i][c];
        for (size_t i = 0; i < nt; ++i)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t p = scene.triangles[i].vertex[k];
                idx[3 * i + k] = p < nv ? p : 0u;
            }
        // Triangles with `vt` whose material has a map_d are tested hit by hit.
        impl_->cut.scene = &scene;
        impl_->cut.tested.assign(nt, 0);
        bool any_cut = false;
        for (size_t i = 0; i < nt; ++i) {
            const Triangle& tri = scene.triangles[i];
            impl_->cut.tested[i] = tri.textured() && tri.material < scene.materials.size() &&
                                   scene.materials[tri.material].map_d.present();
            any_cut |= impl_->cut.tested[i] != 0;
        }
        if (any_cut) {
            rtcSetGeometryUserData(geom, &impl_->cut);
            rtcSetGeometryOccludedFilterFunction(geom, occlusion_filter);
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometry(impl_->scene, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(impl_->scene);
    if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
        throw std::runtime_error("Embree: building the occlusion scene failed");
    if (!scene.bounds.empty)
        impl_->epsilon =
            1e-4 * glm::length(glm::dvec3(scene.bounds.max) - glm::dvec3(scene.bounds.min));
}

ExactVisibility::~ExactVisibility() = default;

// The segment from P to the light (a ray for a directional light), both ends moved inward by
// epsilon: V = 0 when it meets a triangle (SPEC §3.5).
double ExactVisibility::visibility(const glm::dvec3& P, const glm::dvec3& vL,
                                   double distance) const {
    const double eps = impl_->epsilon;
    const double far =
        std::isinf(distance) ? std::numeric_limits<double>::infinity() : distance - eps;
    if (!(far > eps)) return 1.0;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRay ray;
    ray.org_x = static_cast<float>(P.x);
    ray.org_y = static_cast<float>(P.y);
    ray.org_z = static_cast<float>(P.z);
    ray.dir_x = static_cast<float>(vL.x);
    ray.dir_y = static_cast<float>(vL.y);
    ray.dir_z = static_cast<float>(vL.z);
    ray.tnear = static_cast<float>(eps);
    ray.tfar = static_cast<float>(far);
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(impl_->scene, &context, &ray);
    return ray.tfar == -std::numeric_limits<float>::infinity() ? 0.0 : 1.0;
}

// docs/shadows.md, "The lookup", step by step.
double shadow_map_visibility(const ShadowMap& m, const glm::dvec3& P, const glm::dvec3& N,
                             const glm::dvec3& vL) {
    const bool ortho = m.kind == ShadowMap::Kind::Orthographic;
    const bool cube = m.kind == ShadowMap::Kind::Cube;
    const double scale = m.scale, R = m.resolution;
    const int r = m.radius;
    glm::dvec3 d = P - glm::dvec3(m.origin);
    // 1. The size of a texel at P.
    double z0 = glm::dot(d, glm::dvec3(m.forward));
    if (cube) z0 = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    const double t = ortho ? 1.0 / scale : z0 / scale;
    // 2. tan θ, cos θ = N·vL clamped to [0.05, 1].
    const double c = std::clamp(glm::dot(N, vL), 0.05, 1.0);
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double tan_theta = sin_theta / c;
    // 3. The lookup point: P moved along N by normal_offset · sin θ texels.
    d += N * (t * m.normal_offset * sin_theta);
    // 4. Its face, depth and texel position.
    int face = 0;
    glm::dvec3 right(m.right), up(m.up), forward(m.forward);
    if (cube) {
        const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
        const int axis = (ax >= ay && ax >= az) ? 0 : (ay >= az) ? 1 : 2;
        face = 2 * axis + (d[axis] < 0.0 ? 1 : 0);
        glm::vec3 fr, fu, ff;
        cube_face_axes(face, fr, fu, ff);
        right = glm::dvec3(fr);
        up = glm::dvec3(fu);
        forward = glm::dvec3(ff);
    }
    const double zp = glm::dot(d, forward);
    if (!ortho && !(zp > 0.0)) return 1.0;  // behind the light's eye
    double u, v;
    if (ortho) {
        u = glm::dot(d, right) * scale + R / 2;
        v = R / 2 - glm::dot(d, up) * scale;
    } else {
        u = glm::dot(d, right) / zp * scale + R / 2;
        v = R / 2 - glm::dot(d, up) / zp * scale;
    }
    u = std::clamp(u, -(r + 2.0), R + r + 2.0);
    v = std::clamp(v, -(r + 2.0), R + r + 2.0);
    // 5. The receiver's biased depth.
    const double zr = zp - t * (m.bias + m.slope_bias * tan_theta);
    // 6. Compare with the stored depths: lit where zr ≤ depth.
    const size_t face_base = static_cast<size_t>(face) * m.resolution * m.resolution;
    auto lit = [&](long long i, long long j) {
        i = std::clamp<long long>(i, 0, m.resolution - 1);
        j = std::clamp<long long>(j, 0, m.resolution - 1);
        const float depth =
            m.depth[face_base + static_cast<size_t>(j) * m.resolution + static_cast<size_t>(i)];
        return zr <= static_cast<double>(depth) ? 1.0 : 0.0;
    };
    if (r == 0)
        return lit(static_cast<long long>(std::floor(u)), static_cast<long long>(std::floor(v)));
    // PCF: a tent of radius r texels over the 2r × 2r texels around (u, v).
    const long long i0 = static_cast<long long>(std::floor(u - 0.5)) - (r - 1);
    const long long j0 = static_cast<long long>(std::floor(v - 0.5)) - (r - 1);
    auto tent = [&](double x, double centre) {
        return std::max(0.0, r - std::abs(x - centre)) / (double(r) * r);
    };
    double V = 0.0;
    for (long long j = j0; j < j0 + 2 * r; ++j)
        for (long long i = i0; i < i0 + 2 * r; ++i)
            V += tent(u, i + 0.5) * tent(v, j + 0.5) * lit(i, j);
    return V;
}

glm::dvec3 shadowed_contribution(const SurfacePoint& s, const Shading& sh, bool shadowed,
                                 size_t sub, const glm::dvec3& vL, const glm::dvec3& E,
                                 double distance) {
    const glm::dvec3 c = light_contribution(s, sh, vL, E);
    if (!shadowed || !sh.shadowing || sh.shadowing->mode == Shadowing::Mode::Off) return c;
    if (c == glm::dvec3(0.0)) return c;
    const Shadowing& w = *sh.shadowing;
    auto from_map = [&] {
        const ShadowMap* m = w.maps ? w.maps->find(sh.light_index, sub) : nullptr;
        if (!m) throw std::logic_error("reference: a shadowed light without its shadow map");
        return shadow_map_visibility(*m, s.P, s.N, vL);
    };
    auto exact = [&] {
        if (!w.exact) throw std::logic_error("reference: exact shadows without ExactVisibility");
        return w.exact->visibility(s.P, vL, distance);
    };
    switch (w.mode) {
        case Shadowing::Mode::Maps:
            return c * from_map();
        case Shadowing::Mode::Exact:
            return c * exact();
        case Shadowing::Mode::Compare: {
            const double V = from_map();
            if (sh.mismatch && std::abs(V - exact()) > 0.5) *sh.mismatch = true;
            return c * V;
        }
        default:
            return c;
    }
}

VisibilityMismatch visibility_mismatch(const Scene& scene, const VisibilityBuffer& vis,
                                       const ShadowMaps& maps, const ExactVisibility& exact,
                                       int threads) {
    Shadowing w;
    w.mode = Shadowing::Mode::Compare;
    w.maps = &maps;
    w.exact = &exact;
    std::atomic<size_t> covered{0}, mismatched{0};
    const int n = std::max(1, std::min(resolve_threads(threads), std::max(vis.height, 1)));
    parallel_run(n, [&](int t) {
        size_t c = 0, m = 0;
        const int y0 = static_cast<int>(static_cast<long long>(vis.height) * t / n);
        const int y1 = static_cast<int>(static_cast<long long>(vis.height) * (t + 1) / n);
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < vis.width; ++x) {
                const std::uint32_t prim = vis.prim[static_cast<size_t>(y) * vis.width + x];
                if (prim == VisibilityBuffer::kMiss) continue;
                ++c;
                bool mismatch = false;
                radiance(surface_point(scene, x, y, prim), scene, w, &mismatch);
                if (mismatch) ++m;
            }
        covered += c;
        mismatched += m;
    });
    return {covered.load(), mismatched.load()};
}

}  // namespace clshade::reference
