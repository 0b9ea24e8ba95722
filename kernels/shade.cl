/* clshade — shade: G-buffer × lights -> linear RGB (SPEC §3.2).
 *
 * Each work-item shades CLS_W consecutive G-buffer points held in vectors; every light is
 * uniform across the lanes and is read once per work-item. L = Ka∘Ia + Ke + Σ E∘(Kd·max(0,N·vL)
 * + Ks·S), or Kd for illum 0, computed as base + Kd∘Σ E·max(0,N·vL) + Ks∘Σ E·S. The point count
 * is padded by the host to a multiple of CLS_W.
 */

/* Per-pixel sums over the lights: Σ E·max(0,N·vL) and Σ E·S, RGB. Kd and Ks are the same for
 * every light of a pixel, so they multiply the sums once at the end instead of every term. */
typedef struct {
    float3W diffuse, specular;
} LightSums;

/* Which lanes have N·vL > 0. SPEC §3.2 sets S = 0 wherever N·vL ≤ 0, so L jumps there (by
 * E·Ks·S, which need not be small) while every other term is continuous. Within float rounding
 * of 0 (|N·vL| < 1e-5: N, P and vL each carry ~1e-7 of error) the float product can take the
 * other sign than the double-precision reference; on a device with doubles those lanes — a few
 * in a million — are decided again in double from the G-buffer's residual planes, so the jump
 * falls where the reference puts it (kernels/lights/<type>.h, <type>_lit_precise). Elsewhere
 * the float sign is the answer. */
#define CLS_SIGN_BAND 1e-5f

/* Adds one light's E·max(0,N·vL) and E·S, E = attenuation · colour (colour uniform); `lit` holds
 * the lanes taken as N·vL > 0 (the float sign; correct_sign fixes the rare lane it gets wrong). */
inline void add_light(LightSums* sum, Incident in, floatW NoL, intW lit, float4 colour, float3W V,
                      floatW NoV, floatW Ns) {
    floatW VoL = dot3W(V, in.vL);
    floatW d = in.attenuation * diffuse_term(NoL);
    floatW s = in.attenuation * specular_term(V, in.vL, NoL, lit, NoV, VoL, Ns);
    sum->diffuse.x += d * colour.x;
    sum->diffuse.y += d * colour.y;
    sum->diffuse.z += d * colour.z;
    sum->specular.x += s * colour.x;
    sum->specular.y += s * colour.y;
    sum->specular.z += s * colour.z;
}

#ifdef CLS_FP64
/* For the `near` lanes whose double-precision sign `lit` differs from the float one (NoL > 0),
 * adds (now lit) or removes (now unlit) the light's E·S that add_light did or did not add. */
inline void correct_sign(LightSums* sum, Incident in, floatW NoL, intW near, intW lit,
                         float4 colour, float3W V, floatW NoV, floatW Ns) {
    intW float_lit = NoL > 0.0f;
    intW flip = near & (lit ^ float_lit);
    if (!anyW(flip)) return;
    floatW VoL = dot3W(V, in.vL);
    floatW S = in.attenuation * specular_term(V, in.vL, NoL, flip, NoV, VoL, Ns); /* 0 off flip */
    floatW s = select(-S, S, lit);
    sum->specular.x += s * colour.x;
    sum->specular.y += s * colour.y;
    sum->specular.z += s * colour.z;
}
#endif

/* The kernel's light arguments: a record array and its length for each type of CLS_LIGHT_TYPES. */
#define CLS_LIGHT_ARGS(name, Record) __global const Record *name##_lights, uint name##_count,

/* A shadowed light's visibility (kernels/shadow.h) multiplies its attenuation; the slot is
 * uniform across the lanes, so an unshadowed light pays one compare. */
#define CLS_APPLY_SHADOW(name, light, in)                                        \
    {                                                                            \
        float slot = name##_shadow(light);                                       \
        if (slot != 0.0f) in.attenuation *= shadow_visibility(&sh, slot, in.vL); \
    }

/* One light type's loop: every record adds its E·max(0,N·vL) and E·S to the sums. */
#define CLS_LIGHT_LOOP(name, Record)                                            \
    for (uint l = 0; l < name##_count; ++l) {                                   \
        Record light = name##_lights[l];                                        \
        Incident in = name##_incident(light, P);                                \
        CLS_APPLY_SHADOW(name, light, in)                                       \
        floatW NoL = dot3W(N, in.vL);                                           \
        near_any |= fabs(NoL) < CLS_SIGN_BAND;                                  \
        add_light(&sum, in, NoL, NoL > 0.0f, name##_colour(light), V, NoV, Ns); \
    }

/* The same type's correction loop (CLS_FP64): where the double sign of N·vL differs from the
 * float one, that light's E·S moves in or out of the sum. */
#define CLS_LIGHT_CORRECTION_LOOP(name, Record)                                           \
    for (uint l = 0; l < name##_count; ++l) {                                             \
        Record light = name##_lights[l];                                                  \
        Incident in = name##_incident(light, P);                                          \
        CLS_APPLY_SHADOW(name, light, in)                                                 \
        floatW NoL = dot3W(N, in.vL);                                                     \
        intW near = fabs(NoL) < CLS_SIGN_BAND;                                            \
        if (anyW(near))                                                                   \
            correct_sign(&sum, in, NoL, near, name##_lit_precise(light, gbuf, stride, g), \
                         name##_colour(light), V, NoV, Ns);                               \
    }

__kernel void shade(__global const float* gbuf, uint stride,
                    CLS_LIGHT_TYPES(CLS_LIGHT_ARGS) __global const ClsShadowMap* shadow_maps,
                    uint shadow_map_count, __global const float* shadow_texels,
                    __global float* out /* 3 planes of `stride` floats: R, G, B */) {
    uint g = get_global_id(0); /* points g·W … g·W+W−1 */
    if (g * CLS_W >= stride) return;
#define PLANE(p) vloadW(g, gbuf + (p)*stride)
    float3W P = {PLANE(CLS_PLANE_PX), PLANE(CLS_PLANE_PY), PLANE(CLS_PLANE_PZ)};
    float3W N = {PLANE(CLS_PLANE_NX), PLANE(CLS_PLANE_NY), PLANE(CLS_PLANE_NZ)};
    float3W V = {PLANE(CLS_PLANE_VX), PLANE(CLS_PLANE_VY), PLANE(CLS_PLANE_VZ)};
    float3W Kd = {PLANE(CLS_PLANE_KDR), PLANE(CLS_PLANE_KDG), PLANE(CLS_PLANE_KDB)};
    float3W Ks = {PLANE(CLS_PLANE_KSR), PLANE(CLS_PLANE_KSG), PLANE(CLS_PLANE_KSB)};
    floatW Ns = PLANE(CLS_PLANE_NS);
    floatW NoV = dot3W(N, V);
    LightSums sum = {{(floatW)0.0f, (floatW)0.0f, (floatW)0.0f},
                     {(floatW)0.0f, (floatW)0.0f, (floatW)0.0f}};
    /* The shadow lookups' P and N: in double from the residual planes where the device has
     * doubles (kernels/shadow.h), read only when some light is shadowed. */
    ShadowInputs sh;
    sh.maps = shadow_maps;
    sh.texels = shadow_texels;
    if (shadow_map_count > 0) {
#ifdef CLS_FP64
        double3W Pd = load_precise(gbuf, stride, g, CLS_PLANE_PX, CLS_PLANE_PX_LO);
        double3W Nd = load_precise(gbuf, stride, g, CLS_PLANE_NX, CLS_PLANE_NX_LO);
        sh.P.x = Pd.x;
        sh.P.y = Pd.y;
        sh.P.z = Pd.z;
        sh.N.x = Nd.x;
        sh.N.y = Nd.y;
        sh.N.z = Nd.z;
#else
        sh.P.x = P.x;
        sh.P.y = P.y;
        sh.P.z = P.z;
        sh.N.x = N.x;
        sh.N.y = N.y;
        sh.N.z = N.z;
#endif
    }

    intW near_any = (intW)0; /* lanes where some light's N·vL fell inside CLS_SIGN_BAND */
    CLS_LIGHT_TYPES(CLS_LIGHT_LOOP)
#ifdef CLS_FP64
    /* Rare (a work-item whose lanes came within rounding of a terminator): go over the lights
     * again and fix the sign decisions. Kept out of the main loops, where a branch would cost 2×.
     */
    if (anyW(near_any)) {
        CLS_LIGHT_TYPES(CLS_LIGHT_CORRECTION_LOOP)
    }
#endif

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
