/* clshade — shade: G-buffer × lights -> linear RGB (SPEC §3.2).
 *
 * Each work-item shades CLS_W consecutive G-buffer points held in vectors; every light is
 * uniform across the lanes and is read once per work-item. L = Ka∘Ia + Ke + Σ E∘(Kd·max(0,N·vL)
 * + Ks·S), or Kd for illum 0, computed as base + Kd∘Σ E·max(0,N·vL) + Ks∘Σ E·S. The point count is padded by the host to a multiple of CLS_W.
 */

/* Per-pixel sums over the lights: Σ E·max(0,N·vL) and Σ E·S, RGB. Kd and Ks are the same for
 * every light of a pixel, so they multiply the sums once at the end instead of every term. */
typedef struct {
    float3W diffuse, specular;
} LightSums;

/* Adds one light's E·max(0,N·vL) and E·S, E = attenuation · colour (colour uniform). */
inline void add_light(LightSums* sum, Incident in, float4 colour, float3W N, float3W V,
                      floatW NoV, floatW Ns) {
    floatW NoL = dot3W(N, in.vL);
    floatW VoL = dot3W(V, in.vL);
    floatW d = in.attenuation * diffuse_term(NoL);
    floatW s = in.attenuation * specular_term(V, in.vL, NoL, NoV, VoL, Ns);
    sum->diffuse.x += d * colour.x;
    sum->diffuse.y += d * colour.y;
    sum->diffuse.z += d * colour.z;
    sum->specular.x += s * colour.x;
    sum->specular.y += s * colour.y;
    sum->specular.z += s * colour.z;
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
    floatW NoV = dot3W(N, V);
    LightSums sum = {{(floatW)0.0f, (floatW)0.0f, (floatW)0.0f},
                     {(floatW)0.0f, (floatW)0.0f, (floatW)0.0f}};

    for (uint l = 0; l < point_count; ++l) {
        ClsPointLight light = points[l];
        add_light(&sum, point_incident(light.position_inv_range, P), light.intensity, N, V, NoV,
                  Ns);
    }
    for (uint l = 0; l < spot_count; ++l) {
        ClsSpotLight light = spots[l];
        add_light(&sum, spot_incident(light, P), light.intensity, N, V, NoV, Ns);
    }
    for (uint l = 0; l < directional_count; ++l) {
        ClsDirectionalLight light = directionals[l];
        add_light(&sum, directional_incident(light), light.radiance, N, V, NoV, Ns);
    }

    /* illum 0: L = Kd, no lighting; otherwise the light-independent base plus
     * Kd∘Σ E·max(0,N·vL) + Ks∘Σ E·S. */
    intW unlit = PLANE(CLS_PLANE_UNLIT) != 0.0f;
    floatW r = PLANE(CLS_PLANE_BASER) + Kd.x * sum.diffuse.x + Ks.x * sum.specular.x;
    floatW gr = PLANE(CLS_PLANE_BASEG) + Kd.y * sum.diffuse.y + Ks.y * sum.specular.y;
    floatW b = PLANE(CLS_PLANE_BASEB) + Kd.z * sum.diffuse.z + Ks.z * sum.specular.z;
    vstoreW(select(r, Kd.x, unlit), g, out);
    vstoreW(select(gr, Kd.y, unlit), g, out + stride);
    vstoreW(select(b, Kd.z, unlit), g, out + 2 * stride);
#undef PLANE
}
