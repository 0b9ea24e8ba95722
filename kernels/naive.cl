/* clshade — the naive shade kernel, kept as the benchmarks' baseline (bench/, naive_kernel).
 *
 * One work-item a shading point and a plain loop over the lights, with float3 math and the
 * library's pow: the kernel one writes first. Built as its own program (clshade_types.h +
 * naive.cl); the real shade kernel is kernels/shade.cl. Same G-buffer planes, same output.
 */

inline float3 naive_plane3(__global const float* g, uint stride, int p, uint i) {
    return (float3)(g[p * stride + i], g[(p + 1) * stride + i], g[(p + 2) * stride + i]);
}

/* E∘(Kd·max(0,N·vL) + Ks·S), S by the program's specular model, 0 where N·vL ≤ 0. */
inline float3 naive_light(float3 N, float3 V, float3 vL, float3 E, float3 Kd, float3 Ks, float Ns) {
    float NoL = dot(N, vL);
    float S = 0.0f;
    if (NoL > 0.0f) {
#ifdef CLS_SPECULAR_PHONG
        float3 R = 2.0f * NoL * N - vL;
        S = pow(fmax(dot(R, V), 0.0f), Ns);
#else
        float3 H = normalize(vL + V);
        S = pow(fmax(dot(N, H), 0.0f), Ns);
#endif
    }
    return E * (Kd * fmax(NoL, 0.0f) + Ks * S);
}

inline float naive_range(float d, float inv_range) {
    if (inv_range == 0.0f) return 1.0f;
    float r = d * inv_range;
    return clamp(1.0f - r * r * r * r, 0.0f, 1.0f);
}

__kernel void shade_naive(__global const float* gbuf, uint stride, uint count,
                          __global const ClsPointLight* points, uint point_count,
                          __global const ClsSpotLight* spots, uint spot_count,
                          __global const ClsDirectionalLight* directionals, uint directional_count,
                          __global float* out) {
    uint i = get_global_id(0);
    if (i >= count) return;
    float3 P = naive_plane3(gbuf, stride, CLS_PLANE_PX, i);
    float3 N = naive_plane3(gbuf, stride, CLS_PLANE_NX, i);
    float3 V = naive_plane3(gbuf, stride, CLS_PLANE_VX, i);
    float3 Kd = naive_plane3(gbuf, stride, CLS_PLANE_KDR, i);
    float3 Ks = naive_plane3(gbuf, stride, CLS_PLANE_KSR, i);
    float Ns = gbuf[CLS_PLANE_NS * stride + i];
    float3 L = naive_plane3(gbuf, stride, CLS_PLANE_BASER, i);
    for (uint l = 0; l < point_count; ++l) {
        float3 toL = points[l].position_inv_range.xyz - P;
        float d = length(toL);
        float3 E =
            points[l].intensity.xyz / (d * d) * naive_range(d, points[l].position_inv_range.w);
        L += naive_light(N, V, toL / d, E, Kd, Ks, Ns);
    }
    for (uint l = 0; l < spot_count; ++l) {
        float3 toL = spots[l].position_inv_range.xyz - P;
        float d = length(toL);
        float3 vL = toL / d;
        float cos_theta = dot(-vL, spots[l].direction.xyz);
        float delta = clamp((cos_theta - spots[l].intensity.w) * spots[l].direction.w, 0.0f, 1.0f);
        float falloff = delta * delta * delta * delta;
        float3 E = spots[l].intensity.xyz / (d * d) *
                   naive_range(d, spots[l].position_inv_range.w) * falloff;
        L += naive_light(N, V, vL, E, Kd, Ks, Ns);
    }
    for (uint l = 0; l < directional_count; ++l)
        L += naive_light(N, V, directionals[l].to_light.xyz, directionals[l].radiance.xyz, Kd, Ks,
                         Ns);
    if (gbuf[CLS_PLANE_UNLIT * stride + i] != 0.0f) L = Kd;
    out[i] = L.x;
    out[stride + i] = L.y;
    out[2 * stride + i] = L.z;
}
