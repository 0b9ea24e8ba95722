/* clshade — shade: G-buffer × lights -> linear RGB (SPEC §3.2).
 *
 * Each work-item shades CLS_W consecutive G-buffer points held in vectors; every light is
 * uniform across the lanes and is read once per work-item. L = Ka∘Ia + Ke + Σ E∘(Kd·max(0,N·vL)
 * + Ks·S), or Kd for illum 0. The point count is padded by the host to a multiple of CLS_W.
 */

/* E∘(Kd·max(0,N·vL) + Ks·S) for one light, added to acc. */
inline void add_light(float3W* acc, Incident in, float4 colour, float3W N, float3W V,
                      float3W Kd, float3W Ks, floatW Ns) {
    floatW NoL = dot3W(N, in.vL);
    floatW diffuse = diffuse_term(NoL);
    floatW S = specular_term(N, V, in.vL, NoL, Ns);
    floatW er = in.attenuation * colour.x, eg = in.attenuation * colour.y,
           eb = in.attenuation * colour.z;
    acc->x += er * (Kd.x * diffuse + Ks.x * S);
    acc->y += eg * (Kd.y * diffuse + Ks.y * S);
    acc->z += eb * (Kd.z * diffuse + Ks.z * S);
}

__kernel void shade(__global const float* gbuf, uint stride,
                    __global const ClsPointLight* points, uint point_count,
                    __global const ClsSpotLight* spots, uint spot_count,
                    __global const ClsDirectionalLight* directionals, uint directional_count,
                    __global float* out /* 3 planes of `stride` floats: R, G, B */) {
    uint g = get_global_id(0); /* points g·W … g·W+W−1 */
    if (g * CLS_W >= stride) return;
#define PLANE(p) vloadW(g, gbuf + (p) * stride)
    float3W P = {PLANE(CLS_PLANE_PX), PLANE(CLS_PLANE_PY), PLANE(CLS_PLANE_PZ)};
    float3W N = {PLANE(CLS_PLANE_NX), PLANE(CLS_PLANE_NY), PLANE(CLS_PLANE_NZ)};
    float3W V = {PLANE(CLS_PLANE_VX), PLANE(CLS_PLANE_VY), PLANE(CLS_PLANE_VZ)};
    float3W Kd = {PLANE(CLS_PLANE_KDR), PLANE(CLS_PLANE_KDG), PLANE(CLS_PLANE_KDB)};
    float3W Ks = {PLANE(CLS_PLANE_KSR), PLANE(CLS_PLANE_KSG), PLANE(CLS_PLANE_KSB)};
    floatW Ns = PLANE(CLS_PLANE_NS);
    float3W acc = {(floatW)0.0f, (floatW)0.0f, (floatW)0.0f};

    for (uint l = 0; l < point_count; ++l) {
        ClsPointLight light = points[l];
        add_light(&acc, point_incident(light.position_inv_range, P), light.intensity, N, V, Kd,
                  Ks, Ns);
    }
    for (uint l = 0; l < spot_count; ++l) {
        ClsSpotLight light = spots[l];
        add_light(&acc, spot_incident(light, P), light.intensity, N, V, Kd, Ks, Ns);
    }
    for (uint l = 0; l < directional_count; ++l) {
        ClsDirectionalLight light = directionals[l];
        add_light(&acc, directional_incident(light), light.radiance, N, V, Kd, Ks, Ns);
    }

    /* illum 0: L = Kd, no lighting; otherwise the light-independent base plus the sum. */
    intW unlit = PLANE(CLS_PLANE_UNLIT) != 0.0f;
    vstoreW(select(PLANE(CLS_PLANE_BASER) + acc.x, Kd.x, unlit), g, out);
    vstoreW(select(PLANE(CLS_PLANE_BASEG) + acc.y, Kd.y, unlit), g, out + stride);
    vstoreW(select(PLANE(CLS_PLANE_BASEB) + acc.z, Kd.z, unlit), g, out + 2 * stride);
#undef PLANE
}
