/* clshade — resolve: visibility buffer -> G-buffer (SPEC §3.1).
 *
 * One work-item per covered pixel. From the triangle index alone it rebuilds the pixel-centre
 * camera ray, intersects it with that triangle (Möller–Trumbore) for P and the barycentrics,
 * interpolates the vertex normals (or takes the geometric normal of a face without `vn`), flips
 * N toward the eye, and looks up the material. The shade kernel then needs nothing but planes.
 */

inline float3 load3(__global const float* a, uint i) { return vload3(i, a); }

__kernel void resolve(__global const uint* pixels,     /* pixel index (y·W + x) per point */
                      __global const uint* prims,      /* triangle index per point */
                      uint count,                      /* points to resolve */
                      __global const float* positions, /* xyz per vertex */
                      __global const float* normals,   /* xyz per normal */
                      __global const uint* triangles,  /* v0 v1 v2 n0 n1 n2 material */
                      __global const ClsMaterial* materials,
                      ClsCamera camera, ClsSceneConstants constants,
                      __global float* gbuf, uint stride) {
    uint i = get_global_id(0);
    if (i >= count) return;
    uint pixel = pixels[i];
    uint width = (uint)camera.eye.w;
    float px = (float)(pixel % width) + 0.5f;
    float py = (float)(pixel / width) + 0.5f;
    float sx = (px / camera.eye.w * 2.0f - 1.0f) * camera.right.w;
    float sy = (1.0f - py / camera.forward.w * 2.0f) * camera.up.w;
    float3 eye = camera.eye.xyz;
    float3 dir = normalize(camera.forward.xyz + sx * camera.right.xyz + sy * camera.up.xyz);

    __global const uint* tri = triangles + 7 * prims[i];
    float3 p0 = load3(positions, tri[0]);
    float3 p1 = load3(positions, tri[1]);
    float3 p2 = load3(positions, tri[2]);
    float3 e1 = p1 - p0, e2 = p2 - p0;

    /* Möller–Trumbore: P = eye + t·dir = (1−b1−b2)·p0 + b1·p1 + b2·p2 */
    float3 pvec = cross(dir, e2);
    float det = dot(e1, pvec);
    float3 tvec = eye - p0;
    float3 qvec = cross(tvec, e1);
    float inv_det = 1.0f / det;
    float b1 = dot(tvec, pvec) * inv_det;
    float b2 = dot(dir, qvec) * inv_det;
    float t = dot(e2, qvec) * inv_det;
    /* The rasterizer snaps vertices to 1/4096 pixel, so at grazing angles a covered centre's exact
     * ray may pass just outside the face: keep the plane intersection, barycentrics unclamped
     * (P stays on the ray). A ray parallel to the plane (|cos| < 1e-6), a hit behind the eye or
     * a degenerate face takes the centroid. docs/design.md, "Surface point". */
    float area2 = length(cross(e1, e2));
    if (!(fabs(det) > 1e-6f * area2) || !(t > 0.0f) || !isfinite(b1) || !isfinite(b2)) {
        b1 = b2 = 1.0f / 3.0f;
    }
    float b0 = 1.0f - b1 - b2;
    float3 P = b0 * p0 + b1 * p1 + b2 * p2;

    float3 N;
    if (tri[3] == 0xFFFFFFFFu) {
        N = cross(e1, e2);
    } else {
        N = b0 * load3(normals, tri[3]) + b1 * load3(normals, tri[4]) + b2 * load3(normals, tri[5]);
    }
    N = normalize(N);
    float3 V = normalize(eye - P);
    if (dot(N, V) < 0.0f) N = -N; /* two-sided shading */

    ClsMaterial m = materials[tri[6]];
    float illum = m.Kd.w;
    float3 Ks = illum == 1.0f ? (float3)(0.0f) : m.Ks.xyz; /* illum 1: no specular */
    float3 base = m.Ka.xyz * constants.ambient.xyz + m.Ke.xyz;

    __global float* g = gbuf + i;
    g[CLS_PLANE_PX * stride] = P.x;
    g[CLS_PLANE_PY * stride] = P.y;
    g[CLS_PLANE_PZ * stride] = P.z;
    g[CLS_PLANE_NX * stride] = N.x;
    g[CLS_PLANE_NY * stride] = N.y;
    g[CLS_PLANE_NZ * stride] = N.z;
    g[CLS_PLANE_VX * stride] = V.x;
    g[CLS_PLANE_VY * stride] = V.y;
    g[CLS_PLANE_VZ * stride] = V.z;
    g[CLS_PLANE_KDR * stride] = m.Kd.x;
    g[CLS_PLANE_KDG * stride] = m.Kd.y;
    g[CLS_PLANE_KDB * stride] = m.Kd.z;
    g[CLS_PLANE_KSR * stride] = Ks.x;
    g[CLS_PLANE_KSG * stride] = Ks.y;
    g[CLS_PLANE_KSB * stride] = Ks.z;
    g[CLS_PLANE_NS * stride] = m.Ka.w;
    g[CLS_PLANE_BASER * stride] = base.x;
    g[CLS_PLANE_BASEG * stride] = base.y;
    g[CLS_PLANE_BASEB * stride] = base.z;
    g[CLS_PLANE_UNLIT * stride] = illum == 0.0f ? 1.0f : 0.0f;
    g[CLS_PLANE_KAR * stride] = m.Ka.x;
    g[CLS_PLANE_KAG * stride] = m.Ka.y;
    g[CLS_PLANE_KAB * stride] = m.Ka.z;
}
