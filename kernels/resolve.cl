/* clshade — resolve: visibility buffer -> G-buffer (SPEC §3.1).
 *
 * One work-item per covered pixel. From the triangle index alone it rebuilds the pixel-centre
 * camera ray, intersects it with that triangle (Möller–Trumbore) for P and the barycentrics,
 * interpolates the vertex normals (or takes the geometric normal of a face without `vn`), flips
 * N toward the eye, and looks up the material. The shade kernel then needs nothing but planes.
 */

/* The geometry is computed in double where the device has doubles (CLS_FP64), else in float:
 * P, N and the two-sided flip then come out as the double-precision reference has them, and
 * the G-buffer keeps the residuals (value − float) for the shade kernel's sign decisions. */
#ifdef CLS_FP64
typedef double real;
typedef double3 real3;
#define convert_real3 convert_double3
#define REAL(hi, lo) ((double)(hi) + (double)(lo))
#else
typedef float real;
typedef float3 real3;
#define convert_real3 convert_float3
#define REAL(hi, lo) (hi)
#endif

inline real3 load3(__global const float* a, uint i) { return convert_real3(vload3(i, a)); }
inline real3 real3_of(float4 hi, float4 lo) {
    return (real3)(REAL(hi.x, lo.x), REAL(hi.y, lo.y), REAL(hi.z, lo.z));
}

/* Writes a real as its float and, for doubles, the residual (the value − that float). */
inline void store_split(__global float* g, uint stride, int hi_plane, int lo_plane, real v) {
    float hi = (float)v;
    g[hi_plane * stride] = hi;
    g[lo_plane * stride] = (float)(v - (real)hi);
}

/* What resolve computes for one shading point: the geometry (in `real`) and the material values.
 * The resolve kernels store them to the G-buffer; the fused frame kernel (shade.cl, shade_frame)
 * keeps them in private memory for the W lanes it shades. */
typedef struct {
    real3 P, N, V;
} Geometry;

typedef struct {
    float3 Kd, Ks, Ka, base; /* Ks as used (0 for illum 1); base = Ka∘Ia + Ke */
    float Ns, unlit;         /* unlit: 1 for illum 0 (L = Kd), else 0 */
} MaterialValues;

/* P, N (flipped toward the eye) and V of the pixel `pixel`'s centre on triangle `prim`. */
inline Geometry resolve_geometry(uint pixel, uint prim, __global const float* positions,
                                 __global const float* normals, __global const uint* triangles,
                                 ClsCamera camera) {
    uint width = (uint)camera.eye.w;
    real px = (real)(pixel % width) + 0.5;
    real py = (real)(pixel / width) + 0.5;
    real sx = (px / (real)camera.eye.w * 2.0 - 1.0) * REAL(camera.right.w, camera.right_lo.w);
    real sy = (1.0 - py / (real)camera.forward.w * 2.0) * REAL(camera.up.w, camera.up_lo.w);
    real3 eye = real3_of(camera.eye, camera.eye_lo);
    real3 dir = normalize(real3_of(camera.forward, camera.forward_lo) +
                          sx * real3_of(camera.right, camera.right_lo) +
                          sy * real3_of(camera.up, camera.up_lo));

    __global const uint* tri = triangles + CLS_TRI_UINTS * prim;
    real3 p0 = load3(positions, tri[CLS_TRI_V0]);
    real3 p1 = load3(positions, tri[CLS_TRI_V0 + 1]);
    real3 p2 = load3(positions, tri[CLS_TRI_V0 + 2]);
    real3 e1 = p1 - p0, e2 = p2 - p0;

    /* Möller–Trumbore: P = eye + t·dir = (1−b1−b2)·p0 + b1·p1 + b2·p2 */
    real3 pvec = cross(dir, e2);
    real det = dot(e1, pvec);
    real3 tvec = eye - p0;
    real3 qvec = cross(tvec, e1);
    real inv_det = 1.0 / det;
    real b1 = dot(tvec, pvec) * inv_det;
    real b2 = dot(dir, qvec) * inv_det;
    real t = dot(e2, qvec) * inv_det;
    /* The rasterizer snaps vertices to 1/4096 pixel, so at grazing angles a covered centre's exact
     * ray may pass just outside the face: keep the plane intersection, barycentrics unclamped
     * (P stays on the ray). A ray parallel to the plane (|cos| < 1e-6), a hit behind the eye or
     * a degenerate face takes the centroid. docs/design.md, "Surface point". */
    real area2 = length(cross(e1, e2));
    if (!(fabs(det) > 1e-6 * area2) || !(t > 0.0) || !isfinite(b1) || !isfinite(b2)) {
        b1 = b2 = 1.0 / 3.0;
    }
    real b0 = 1.0 - b1 - b2;
    Geometry g;
    g.P = b0 * p0 + b1 * p1 + b2 * p2;

    real3 N;
    if (tri[CLS_TRI_N0] == CLS_TRI_NO_NORMAL) {
        N = cross(e1, e2);
    } else {
        N = b0 * load3(normals, tri[CLS_TRI_N0]) + b1 * load3(normals, tri[CLS_TRI_N0 + 1]) +
            b2 * load3(normals, tri[CLS_TRI_N0 + 2]);
    }
    N = normalize(N);
    g.V = normalize(eye - g.P);
    if (dot(N, g.V) < 0.0) N = -N; /* two-sided shading */
    g.N = N;
    return g;
}

/* Triangle `prim`'s material as shading uses it. */
inline MaterialValues resolve_material_values(uint prim, __global const uint* triangles,
                                              __global const ClsMaterial* materials,
                                              ClsSceneConstants constants) {
    __global const uint* tri = triangles + CLS_TRI_UINTS * prim;
    ClsMaterial m = materials[tri[CLS_TRI_MATERIAL]];
    float illum = m.Kd.w;
    MaterialValues v;
    v.Kd = m.Kd.xyz;
    v.Ks = illum == 1.0f ? (float3)(0.0f) : m.Ks.xyz; /* illum 1: no specular */
    v.Ka = m.Ka.xyz;
    v.base = m.Ka.xyz * constants.ambient.xyz + m.Ke.xyz;
    v.Ns = m.Ka.w;
    v.unlit = illum == 0.0f ? 1.0f : 0.0f;
    return v;
}

/* Two kernels share the work so that neither writes more than 15 planes: a work-item storing
 * to all 29 planes keeps 29 write streams open, and on PoCL's CPU device that ran 5× slower
 * (210 ms against 40 + 30 ms for a 1920×1080 frame). The frame path (shade.cl, shade_frame)
 * writes no G-buffer at all; these kernels serve the G-buffer path (tests, benchmarks). */

/* The geometry planes: P, N, V and the residuals of P and N. */
__kernel void resolve(__global const uint* pixels,     /* pixel index (y·W + x) per point */
                      __global const uint* prims,      /* triangle index per point */
                      uint count,                      /* points to resolve; [count, stride) pad */
                      __global const float* positions, /* xyz per vertex */
                      __global const float* normals,   /* xyz per normal */
                      __global const uint* triangles,  /* CLS_TRI_UINTS a triangle */
                      ClsCamera camera, __global float* gbuf, uint stride) {
    uint i = get_global_id(0);
    if (i >= stride) return;
    if (i >= count) { /* padding: zeros, which shade to harmless zeros */
        for (int p = CLS_PLANE_PX; p <= CLS_PLANE_VZ; ++p) gbuf[p * stride + i] = 0.0f;
        for (int p = CLS_PLANE_PX_LO; p <= CLS_PLANE_NZ_LO; ++p) gbuf[p * stride + i] = 0.0f;
        return;
    }
    Geometry geo = resolve_geometry(pixels[i], prims[i], positions, normals, triangles, camera);
    __global float* g = gbuf + i;
    store_split(g, stride, CLS_PLANE_PX, CLS_PLANE_PX_LO, geo.P.x);
    store_split(g, stride, CLS_PLANE_PY, CLS_PLANE_PY_LO, geo.P.y);
    store_split(g, stride, CLS_PLANE_PZ, CLS_PLANE_PZ_LO, geo.P.z);
    store_split(g, stride, CLS_PLANE_NX, CLS_PLANE_NX_LO, geo.N.x);
    store_split(g, stride, CLS_PLANE_NY, CLS_PLANE_NY_LO, geo.N.y);
    store_split(g, stride, CLS_PLANE_NZ, CLS_PLANE_NZ_LO, geo.N.z);
    g[CLS_PLANE_VX * stride] = (float)geo.V.x;
    g[CLS_PLANE_VY * stride] = (float)geo.V.y;
    g[CLS_PLANE_VZ * stride] = (float)geo.V.z;
}

/* The material planes: Kd, Ks as used, Ns, Ka∘Ia + Ke, the unlit flag and Ka. */
__kernel void resolve_material(__global const uint* prims, /* triangle index per point */
                               uint count,                 /* [count, stride) pad */
                               __global const uint* triangles,
                               __global const ClsMaterial* materials, ClsSceneConstants constants,
                               __global float* gbuf, uint stride) {
    uint i = get_global_id(0);
    if (i >= stride) return;
    if (i >= count) {
        for (int p = CLS_PLANE_KDR; p <= CLS_PLANE_KAB; ++p) gbuf[p * stride + i] = 0.0f;
        return;
    }
    MaterialValues m = resolve_material_values(prims[i], triangles, materials, constants);
    __global float* g = gbuf + i;
    g[CLS_PLANE_KDR * stride] = m.Kd.x;
    g[CLS_PLANE_KDG * stride] = m.Kd.y;
    g[CLS_PLANE_KDB * stride] = m.Kd.z;
    g[CLS_PLANE_KSR * stride] = m.Ks.x;
    g[CLS_PLANE_KSG * stride] = m.Ks.y;
    g[CLS_PLANE_KSB * stride] = m.Ks.z;
    g[CLS_PLANE_NS * stride] = m.Ns;
    g[CLS_PLANE_BASER * stride] = m.base.x;
    g[CLS_PLANE_BASEG * stride] = m.base.y;
    g[CLS_PLANE_BASEB * stride] = m.base.z;
    g[CLS_PLANE_UNLIT * stride] = m.unlit;
    g[CLS_PLANE_KAR * stride] = m.Ka.x;
    g[CLS_PLANE_KAG * stride] = m.Ka.y;
    g[CLS_PLANE_KAB * stride] = m.Ka.z;
}
