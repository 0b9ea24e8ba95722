/* clshade — resolve_texture: texture coordinates and the MTL maps (SPEC §3.6).
 *
 * Runs after resolve and resolve_material, one work-item a point. It rebuilds the pixel's ray and
 * its triangle's barycentrics (as resolve does), writes the texture coordinates (CLS_PLANE_U/V),
 * and for a material with colour or scalar maps computes the pixel's exact footprint — the rays
 * through the neighbouring pixel centres (x+1, y) and (x, y+1) meeting the same triangle's plane
 * — filters each map over it (trilinear or anisotropic, docs/textures.md) and multiplies Ka, Kd,
 * Ks, Ns (and Ka∘Ia + Ke) in their planes. A material with a `norm` or `bump` map also gets its
 * shading normal perturbed (docs/textures.md, "Normal and bump maps"): the interpolated normal
 * (before §3.1's flip) through the normal map in the triangle's tangent frame, then through the
 * bump map's height differences over the pixel's footprint, then flipped as resolve flipped it;
 * the N planes (and their residuals) are rewritten. A material without maps leaves its planes as
 * resolve and resolve_material wrote them, bit for bit. Coordinates and weights are `real`
 * (double where the device has doubles: kernels/resolve.cl), texels float.
 */

#ifdef CLS_FP64
typedef double2 real2;
typedef double4 real4;
#define convert_real2 convert_double2
#define convert_real4 convert_double4
#else
typedef float2 real2;
typedef float4 real4;
#define convert_real2 convert_float2
#define convert_real4 convert_float4
#endif

/* Barycentrics (b1, b2) of `dir` from `eye` meeting the plane of (p0, p1, p2), Möller–Trumbore;
 * returns 0 where the ray is parallel to the plane (|cos| < 1e-6), the hit is behind the eye or
 * a value is not finite. */
inline int plane_barycentrics(real3 eye, real3 dir, real3 p0, real3 e1, real3 e2, real* b1,
                              real* b2) {
    real3 pvec = cross(dir, e2);
    real det = dot(e1, pvec);
    real3 tvec = eye - p0;
    real3 qvec = cross(tvec, e1);
    real inv_det = 1.0 / det;
    *b1 = dot(tvec, pvec) * inv_det;
    *b2 = dot(dir, qvec) * inv_det;
    real t = dot(e2, qvec) * inv_det;
    real area2 = length(cross(e1, e2));
    return fabs(det) > 1e-6 * area2 && t > 0.0 && isfinite(*b1) && isfinite(*b2);
}

/* The SPEC §1 ray direction through (px, py), unit length. */
inline real3 pixel_direction(ClsCamera camera, real px, real py) {
    real sx = (px / (real)camera.eye.w * 2.0 - 1.0) * REAL(camera.right.w, camera.right_lo.w);
    real sy = (1.0 - py / (real)camera.forward.w * 2.0) * REAL(camera.up.w, camera.up_lo.w);
    return normalize(real3_of(camera.forward, camera.forward_lo) +
                     sx * real3_of(camera.right, camera.right_lo) +
                     sy * real3_of(camera.up, camera.up_lo));
}

/* Texel (x, y) of a level: repeat (x mod w) or, with -clamp on, the nearest edge texel. */
inline float4 texel_at(__global const float4* texels, uint offset, int w, int h, int x, int y,
                       int clamp_edges) {
    if (clamp_edges) {
        x = clamp(x, 0, w - 1);
        y = clamp(y, 0, h - 1);
    } else {
        x %= w;
        y %= h;
        if (x < 0) x += w;
        if (y < 0) y += h;
    }
    return texels[offset + (uint)y * (uint)w + (uint)x];
}

/* Bilinear over the 4 texels around (s, t) at one level: texel (i, j)'s centre is at
 * s = (i + 0.5)/w, t = 1 − (j + 0.5)/h. */
inline real4 bilinear(__global const uint* level, __global const float4* texels, real s, real t,
                      int clamp_edges) {
    uint offset = level[CLS_LEVEL_OFFSET];
    int w = (int)level[CLS_LEVEL_WIDTH], h = (int)level[CLS_LEVEL_HEIGHT];
    /* Repeat: only s − floor(s) matters (exact), which keeps the texel index in range; clamp: a
     * coordinate beyond [-1, 2] reads the edge texels all the same. */
    if (clamp_edges) {
        s = clamp(s, (real)-1.0, (real)2.0);
        t = clamp(t, (real)-1.0, (real)2.0);
    } else {
        s -= floor(s);
        t -= floor(t);
    }
    real x = s * (real)w - 0.5, y = (1.0 - t) * (real)h - 0.5;
    real x0 = floor(x), y0 = floor(y);
    real fx = x - x0, fy = y - y0;
    int i = (int)x0, j = (int)y0;
    real4 a = convert_real4(texel_at(texels, offset, w, h, i, j, clamp_edges));
    real4 b = convert_real4(texel_at(texels, offset, w, h, i + 1, j, clamp_edges));
    real4 c = convert_real4(texel_at(texels, offset, w, h, i, j + 1, clamp_edges));
    real4 d = convert_real4(texel_at(texels, offset, w, h, i + 1, j + 1, clamp_edges));
    return ((real)1.0 - fy) * (((real)1.0 - fx) * a + fx * b) +
           fy * (((real)1.0 - fx) * c + fx * d);
}

/* Trilinear at (s, t) for a footprint of `rho` level-0 texels: λ = e + ρ/2^e − 1 with
 * e = ⌊log2 ρ⌋ (log2 made linear between powers of two, as OpenImageIO's TextureSystem and GPUs
 * take it; exact at powers of two), clamped to [0, levels − 1] (a footprint that is not finite
 * takes the last level), and the two levels around λ blended by its fraction. */
inline real4 trilinear(__global const uint* tex, __global const uint* levels,
                       __global const float4* texels, real s, real t, real rho, int clamp_edges) {
    int count = (int)tex[CLS_TEX_LEVELS];
    __global const uint* first = levels + CLS_LEVEL_UINTS * tex[CLS_TEX_FIRST_LEVEL];
    real lambda = 0.0;
    if (!isfinite(rho)) {
        lambda = (real)(count - 1);
    } else if (rho > 1.0) {
        int e;
        real m = frexp(rho, &e); /* ρ = m·2^e, m in [½, 1): ⌊log2 ρ⌋ = e − 1, ρ/2^(e−1) = 2m */
        lambda = (real)(e - 2) + 2.0 * m;
    }
    lambda = clamp(lambda, (real)0.0, (real)(count - 1));
    real l0 = floor(lambda);
    real f = lambda - l0;
    int k = (int)l0;
    real4 v = bilinear(first + CLS_LEVEL_UINTS * k, texels, s, t, clamp_edges);
    if (f > 0.0) {
        real4 v1 = bilinear(first + CLS_LEVEL_UINTS * (k + 1), texels, s, t, clamp_edges);
        v = ((real)1.0 - f) * v + f * v1;
    }
    return v;
}

/* One map at texture coordinates uv with footprint derivatives (dudx, dvdx), (dudy, dvdy);
 * `finite` is 0 where a neighbouring ray missed the plane (the footprint is unbounded). */
inline real4 sample_map(__global const float* map, __global const uint* textures,
                        __global const uint* levels, __global const float4* texels, real u, real v,
                        real dudx, real dvdx, real dudy, real dvdy, int finite, uint filter) {
    __global const uint* tex = textures + CLS_TEX_UINTS * (uint)map[CLS_MAP_TEXTURE];
    __global const uint* level0 = levels + CLS_LEVEL_UINTS * tex[CLS_TEX_FIRST_LEVEL];
    real W = (real)level0[CLS_LEVEL_WIDTH], H = (real)level0[CLS_LEVEL_HEIGHT];
    real su = map[CLS_MAP_SU], sv = map[CLS_MAP_SV];
    real s = su * u + (real)map[CLS_MAP_OU], t = sv * v + (real)map[CLS_MAP_OV];
    int clamp_edges = map[CLS_MAP_CLAMP] != 0.0f;
    /* The footprint's axes in (s, t) and their lengths in level-0 texels. */
    real dsx = su * dudx, dtx = sv * dvdx, dsy = su * dudy, dty = sv * dvdy;
    real lx = sqrt((dsx * W) * (dsx * W) + (dtx * H) * (dtx * H));
    real ly = sqrt((dsy * W) * (dsy * W) + (dty * H) * (dty * H));
    if (!finite || !isfinite(lx) || !isfinite(ly))
        return trilinear(tex, levels, texels, s, t, INFINITY, clamp_edges);
    /* Trilinear: the footprint's largest component in level-0 texels (OpenGL 4.6 §8.14's
     * max(m_u, m_v), OpenImageIO's conservative filter width, each axis in its own texels). */
    if (filter != CLS_FILTER_ANISOTROPIC)
        return trilinear(tex, levels, texels, s, t,
                         fmax(fmax(fabs(dsx), fabs(dsy)) * W, fmax(fabs(dtx), fabs(dty)) * H),
                         clamp_edges);
    /* Anisotropic: N = min(16, ceil(major / minor)) trilinear probes of footprint major / N, spread
     * evenly along the major axis, centred on (s, t): probe k at offset ((k + 0.5)/N − 0.5)·axis.
     */
    real major = fmax(lx, ly), minor = fmin(lx, ly);
    real as = lx >= ly ? dsx : dsy, at = lx >= ly ? dtx : dty;
    int n = CLS_ANISO_MAX_PROBES;
    if (minor > 0.0 && major / minor < (real)CLS_ANISO_MAX_PROBES)
        n = max(1, (int)ceil(major / minor));
    real4 sum = (real4)(0.0);
    for (int k = 0; k < n; ++k) {
        real o = ((real)k + 0.5) / (real)n - 0.5;
        sum += trilinear(tex, levels, texels, s + o * as, t + o * at, major / (real)n, clamp_edges);
    }
    return sum / (real)n;
}

/* The triangle's tangents dP/du and dP/dv: the solve of e1 = Δuv1.x·dPdu + Δuv1.y·dPdv,
 * e2 = Δuv2.x·dPdu + Δuv2.y·dPdv (Δuv_k = t_k − t0). Returns 0 where the UV triangle has no
 * area (or a value is not finite): such a face has no tangent frame. */
inline int uv_tangents(real3 e1, real3 e2, real2 d1, real2 d2, real3* dpdu, real3* dpdv) {
    real det = d1.x * d2.y - d2.x * d1.y;
    real inv = 1.0 / det;
    *dpdu = (d2.y * e1 - d1.y * e2) * inv;
    *dpdv = (d1.x * e2 - d2.x * e1) * inv;
    return det != 0.0 && isfinite(inv) && all(isfinite(*dpdu)) && all(isfinite(*dpdv));
}

/* The normal map's texel c (filtered, linear) in the tangent frame around the unit normal N:
 * T = dP/du made perpendicular to N (Gram–Schmidt), B = ±N×T on dP/dv's side (the UV layout's
 * handedness), n = 2c − 1 with its tangent components scaled by -bm, N' = normalize(n.x·T +
 * n.y·B + n.z·N). N itself where dP/du is (nearly) along N or n is not usable. */
inline real3 normal_mapped(real3 N, real3 dpdu, real3 dpdv, real4 c, real strength) {
    real3 T = dpdu - dot(dpdu, N) * N;
    real t_len = length(T);
    if (!(t_len > 1e-6 * length(dpdu))) return N;
    T /= t_len;
    real3 B = cross(N, T);
    if (dot(B, dpdv) < 0.0) B = -B;
    real3 n = (real3)(2.0 * c.x - 1.0, 2.0 * c.y - 1.0, 2.0 * c.z - 1.0);
    real3 r = (strength * n.x) * T + (strength * n.y) * B + n.z * N;
    real r_len = length(r);
    return r_len > 0.0 && isfinite(r_len) ? r / r_len : N;
}

/* The bump map: the surface displaced by bm·h along N, h the filtered height at the pixel's
 * point (h0) and at the neighbouring pixels' points on the triangle's plane (hx, hy; each lookup
 * filtered over the pixel's own footprint), whose positions differ from the pixel's by dPdx,
 * dPdy. The height's gradient in N's tangent plane is g/det, g = Δhx·(dPdy×N) + Δhy·(N×dPdx),
 * det = dPdx·(dPdy×N) (Mikkelsen 2010, "Bump mapping unparametrized surfaces on the GPU"), and
 * N' = normalize(N − bm·g/det). N itself where det is 0 or a value is not finite. */
inline real3 bump_mapped(real3 N, real3 dpdx, real3 dpdy, real h0, real hx, real hy, real bm) {
    real3 r1 = cross(dpdy, N), r2 = cross(N, dpdx);
    real det = dot(dpdx, r1);
    real3 g = (bm * (hx - h0)) * r1 + (bm * (hy - h0)) * r2;
    real3 n = N - g / det;
    real n_len = length(n);
    return n_len > 0.0 && isfinite(n_len) ? n / n_len : N;
}

__kernel void resolve_texture(__global const uint* pixels, __global const uint* prims, uint count,
                              __global const float* positions, __global const float* normals,
                              __global const float* texcoords, __global const uint* triangles,
                              __global const ClsMaterial* materials, __global const float* maps,
                              __global const uint* textures, __global const uint* levels,
                              __global const float4* texels, ClsCamera camera,
                              ClsSceneConstants constants, uint filter, __global float* gbuf,
                              uint stride) {
    uint i = get_global_id(0);
    if (i >= stride) return;
    __global float* g = gbuf + i;
    g[CLS_PLANE_U * stride] = 0.0f;
    g[CLS_PLANE_V * stride] = 0.0f;
    if (i >= count) return;
    __global const uint* tri = triangles + CLS_TRI_UINTS * prims[i];
    if (tri[CLS_TRI_T0] == CLS_TRI_NO_TEXCOORD) return;

    uint pixel = pixels[i];
    uint width = (uint)camera.eye.w;
    real px = (real)(pixel % width) + 0.5;
    real py = (real)(pixel / width) + 0.5;
    real3 eye = real3_of(camera.eye, camera.eye_lo);
    real3 p0 = load3(positions, tri[CLS_TRI_V0]);
    real3 e1 = load3(positions, tri[CLS_TRI_V0 + 1]) - p0;
    real3 e2 = load3(positions, tri[CLS_TRI_V0 + 2]) - p0;
    /* The pixel's own point: as resolve has it (the centroid where the ray misses the plane). */
    real b1, b2;
    int centre = plane_barycentrics(eye, pixel_direction(camera, px, py), p0, e1, e2, &b1, &b2);
    if (!centre) b1 = b2 = 1.0 / 3.0;
    real2 t0 = convert_real2(vload2(tri[CLS_TRI_T0], texcoords));
    real2 t1 = convert_real2(vload2(tri[CLS_TRI_T0 + 1], texcoords));
    real2 t2 = convert_real2(vload2(tri[CLS_TRI_T0 + 2], texcoords));
    real2 uv = ((real)1.0 - b1 - b2) * t0 + b1 * t1 + b2 * t2;
    g[CLS_PLANE_U * stride] = (float)uv.x;
    g[CLS_PLANE_V * stride] = (float)uv.y;

    uint mi = tri[CLS_TRI_MATERIAL];
    __global const float* mm = maps + (size_t)mi * CLS_MAP_SLOTS * CLS_MAP_FLOATS;
    int has_ka = mm[CLS_MAP_KA * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    int has_kd = mm[CLS_MAP_KD * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    int has_ks = mm[CLS_MAP_KS * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    int has_ns = mm[CLS_MAP_NS * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    int has_norm = mm[CLS_MAP_NORM * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    int has_bump = mm[CLS_MAP_BUMP * CLS_MAP_FLOATS + CLS_MAP_TEXTURE] >= 0.0f;
    if (!(has_ka || has_kd || has_ks || has_ns || has_norm || has_bump)) return;

    /* The footprint: the neighbouring pixel centres' rays meeting the triangle's plane. */
    real bx1, bx2, by1, by2;
    int finite = centre;
    finite &=
        plane_barycentrics(eye, pixel_direction(camera, px + 1.0, py), p0, e1, e2, &bx1, &bx2);
    finite &=
        plane_barycentrics(eye, pixel_direction(camera, px, py + 1.0), p0, e1, e2, &by1, &by2);
    real2 duvdx = (bx1 - b1) * (t1 - t0) + (bx2 - b2) * (t2 - t0);
    real2 duvdy = (by1 - b1) * (t1 - t0) + (by2 - b2) * (t2 - t0);

    ClsMaterial m = materials[mi];
    float3 Ka = m.Ka.xyz, Kd = m.Kd.xyz;
    float3 Ks = m.Kd.w == 1.0f ? (float3)(0.0f) : m.Ks.xyz;
    float Ns = m.Ka.w;
#define CLS_SAMPLE(slot)                                                                           \
    sample_map(mm + (slot)*CLS_MAP_FLOATS, textures, levels, texels, uv.x, uv.y, duvdx.x, duvdx.y, \
               duvdy.x, duvdy.y, finite, filter)
    if (has_ka) Ka *= convert_float3(CLS_SAMPLE(CLS_MAP_KA).xyz);
    if (has_kd) Kd *= convert_float3(CLS_SAMPLE(CLS_MAP_KD).xyz);
    if (has_ks) Ks *= convert_float3(CLS_SAMPLE(CLS_MAP_KS).xyz);
    if (has_ns) Ns *= (float)CLS_SAMPLE(CLS_MAP_NS).x;

    if (has_norm || has_bump) {
        /* §3.1's normal before its flip: interpolated (or geometric), unit. */
        real3 N;
        if (tri[CLS_TRI_N0] == CLS_TRI_NO_NORMAL) {
            N = cross(e1, e2);
        } else {
            real b0 = (real)1.0 - b1 - b2;
            N = b0 * load3(normals, tri[CLS_TRI_N0]) + b1 * load3(normals, tri[CLS_TRI_N0 + 1]) +
                b2 * load3(normals, tri[CLS_TRI_N0 + 2]);
        }
        N = normalize(N);
        /* resolve's flip, read back from its planes: the perturbed normal turns with it. */
        real3 flipped = (real3)(REAL(g[CLS_PLANE_NX * stride], g[CLS_PLANE_NX_LO * stride]),
                                REAL(g[CLS_PLANE_NY * stride], g[CLS_PLANE_NY_LO * stride]),
                                REAL(g[CLS_PLANE_NZ * stride], g[CLS_PLANE_NZ_LO * stride]));
        real side = dot(flipped, N) < 0.0 ? -1.0 : 1.0;
        real3 dpdu, dpdv;
        if (has_norm && uv_tangents(e1, e2, t1 - t0, t2 - t0, &dpdu, &dpdv)) {
            __global const float* map = mm + CLS_MAP_NORM * CLS_MAP_FLOATS;
            N = normal_mapped(N, dpdu, dpdv, CLS_SAMPLE(CLS_MAP_NORM), (real)map[CLS_MAP_BM]);
        }
        if (has_bump && finite) {
            __global const float* map = mm + CLS_MAP_BUMP * CLS_MAP_FLOATS;
            real3 dpdx = (bx1 - b1) * e1 + (bx2 - b2) * e2;
            real3 dpdy = (by1 - b1) * e1 + (by2 - b2) * e2;
            real h0 = CLS_SAMPLE(CLS_MAP_BUMP).x;
            real hx = sample_map(map, textures, levels, texels, uv.x + duvdx.x, uv.y + duvdx.y,
                                 duvdx.x, duvdx.y, duvdy.x, duvdy.y, finite, filter)
                          .x;
            real hy = sample_map(map, textures, levels, texels, uv.x + duvdy.x, uv.y + duvdy.y,
                                 duvdx.x, duvdx.y, duvdy.x, duvdy.y, finite, filter)
                          .x;
            N = bump_mapped(N, dpdx, dpdy, h0, hx, hy, (real)map[CLS_MAP_BM]);
        }
        N *= side;
        store_split(g, stride, CLS_PLANE_NX, CLS_PLANE_NX_LO, N.x);
        store_split(g, stride, CLS_PLANE_NY, CLS_PLANE_NY_LO, N.y);
        store_split(g, stride, CLS_PLANE_NZ, CLS_PLANE_NZ_LO, N.z);
    }
#undef CLS_SAMPLE
    float3 base = Ka * constants.ambient.xyz + m.Ke.xyz;
    g[CLS_PLANE_KDR * stride] = Kd.x;
    g[CLS_PLANE_KDG * stride] = Kd.y;
    g[CLS_PLANE_KDB * stride] = Kd.z;
    g[CLS_PLANE_KSR * stride] = Ks.x;
    g[CLS_PLANE_KSG * stride] = Ks.y;
    g[CLS_PLANE_KSB * stride] = Ks.z;
    g[CLS_PLANE_NS * stride] = Ns;
    g[CLS_PLANE_BASER * stride] = base.x;
    g[CLS_PLANE_BASEG * stride] = base.y;
    g[CLS_PLANE_BASEB * stride] = base.z;
    g[CLS_PLANE_KAR * stride] = Ka.x;
    g[CLS_PLANE_KAG * stride] = Ka.y;
    g[CLS_PLANE_KAB * stride] = Ka.z;
}
