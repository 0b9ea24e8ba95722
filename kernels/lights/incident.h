/* clshade — what every light type's kernel function delivers (SPEC §3.2), and the pieces light
 * types share. A light type's kernel file (kernels/lights/<type>.h) provides, for its device
 * record Rec:
 *
 *   Incident <type>_incident(Rec light, float3W P)   vL and the per-lane attenuation at P
 *   float4   <type>_colour(Rec light)                 the RGB that attenuation scales: E = a·colour
 *   float    <type>_shadow(Rec light)                 its shadow slot: 1 + the index of its shadow
 *            map (kernels/shadow.h), 0 when it casts no shadows
 *   intW     <type>_lit_precise(Rec light, pts)   (CLS_FP64 only) the double-precision sign
 *            of N·vL, for the rare lanes the float product cannot decide; `pts` holds the W
 *            points' planes in private memory (plane p of lane k at pts[p·CLS_W + k])
 *
 * and kernels/shade.cl's light loops are generated from CLS_LIGHT_TYPES (kernels/lights/lights.h)
 * over these names. A shadowed light's visibility (SPEC §3.5, kernels/shadow.h) multiplies
 * `attenuation`; a culled light list (SPEC §3.7) changes which records a loop visits, not what
 * it does with them. */

typedef struct {
    float3W vL;         /* unit direction toward the light */
    floatW attenuation; /* E = attenuation · light colour */
} Incident;

/* glTF KHR_lights_punctual range window: max(min(1 − (d/range)⁴, 1), 0); inv_range = 0 → 1. */
inline floatW range_window(floatW d, float inv_range) {
    floatW r = d * inv_range;
    floatW r2 = r * r;
    return clamp(1.0f - r2 * r2, 0.0f, 1.0f);
}

/* Toward a position: d = ‖P_L − P‖, vL = (P_L − P)/d, attenuation 1/d² · window(d). */
inline Incident toward_position(float4 position_inv_range, float3W P) {
    float3W L = {position_inv_range.x - P.x, position_inv_range.y - P.y,
                 position_inv_range.z - P.z};
    floatW d2 = fmax(dot3W(L, L), 1e-30f);
    floatW inv_d = rsqrtW(d2);
    Incident in;
    in.vL.x = L.x * inv_d;
    in.vL.y = L.y * inv_d;
    in.vL.z = L.z * inv_d;
    in.attenuation = inv_d * inv_d;
    if (position_inv_range.w != 0.0f) /* uniform branch: the same for every lane */
        in.attenuation *= range_window(d2 * inv_d, position_inv_range.w); /* d = d²/d */
    return in;
}

#ifdef CLS_FP64
typedef struct {
    doubleW x, y, z;
} double3W;

/* hi + lo of a 3-vector held in planes (hi, hi+1, hi+2) and (lo, lo+1, lo+2) of `pts`. */
inline double3W load_precise(const float* pts, int hi, int lo) {
    double3W v;
    v.x =
        convert_doubleW(vloadW(0, pts + hi * CLS_W)) + convert_doubleW(vloadW(0, pts + lo * CLS_W));
    v.y = convert_doubleW(vloadW(0, pts + (hi + 1) * CLS_W)) +
          convert_doubleW(vloadW(0, pts + (lo + 1) * CLS_W));
    v.z = convert_doubleW(vloadW(0, pts + (hi + 2) * CLS_W)) +
          convert_doubleW(vloadW(0, pts + (lo + 2) * CLS_W));
    return v;
}

/* The double-precision sign of N·(P_L − P), per lane. */
inline intW lit_toward_position(float4 light_position, const float* pts) {
    double3W N = load_precise(pts, CLS_PLANE_NX, CLS_PLANE_NX_LO);
    double3W P = load_precise(pts, CLS_PLANE_PX, CLS_PLANE_PX_LO);
    return positiveW(N.x * ((double)light_position.x - P.x) +
                     N.y * ((double)light_position.y - P.y) +
                     N.z * ((double)light_position.z - P.z));
}
#endif
