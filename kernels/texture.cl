/* clshade — resolve_texture: texture coordinates and the MTL maps (SPEC §3.6).
 *
 * Runs after resolve and resolve_material, one work-item a point. It rebuilds the pixel's ray and
 * its triangle's barycentrics (as resolve does), writes the texture coordinates (CLS_PLANE_U/V),
 * and for a material with colour or scalar maps computes the pixel's exact footprint — the rays
 * through the neighbouring pixel centres (x+1, y) and (x, y+1) meeting the same triangle's plane
 * — filters each map over it (trilinear or anisotropic, docs/textures.md) and multiplies Ka, Kd,
 * Ks, Ns (and Ka∘Ia + Ke) in their planes. A material without maps leaves its planes as
 * resolve_material wrote them, bit for bit. Coordinates and weights are `real` (double where the
 * device has doubles: kernels/resolve.cl), texels float.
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

/* Trilinear at (s, t) for a footprint of `rho` level-0 texels: λ = log2 ρ clamped to
 * [0, levels − 1] (a footprint that is not finite takes the last level), and the two levels
 * around λ blended by its fraction. */
inline real4 trilinear(__global const uint* tex, __global const uint* levels,
                       __global const float4* texels, real s, real t, real rho, int clamp_edges) {
    int count = (int)tex[CLS_TEX_LEVELS];
    __global const uint* first = levels + CLS_LEVEL_UINTS * tex[CLS_TEX_FIRST_LEVEL];
    real lambda = isfinite(rho) ? (rho > 0.0 ? log2(rho) : 0.0) : (real)(count - 1);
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
    if (filter != CLS_FILTER_ANISOTROPIC)
        return trilinear(tex, levels, texels, s, t, fmax(lx, ly), clamp_edges);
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

__kernel void resolve_texture(__global const uint* pixels, __global const uint* prims, uint count,
                              __global const float* positions, __global const float* texcoords,
                              __global const uint* triangles, __global const ClsMaterial* materials,
                              __global const float* maps, __global const uint* textures,
                              __global const uint* levels, __global const float4* texels,
                              ClsCamera camera, ClsSceneConstants constants, uint filter,
                              __global float* gbuf, uint stride) {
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
    if (!(has_ka || has_kd || has_ks || has_ns)) return;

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
