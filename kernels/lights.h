/* clshade — what each light type delivers to W lanes of surface points (SPEC §3.2): the unit
 * direction toward the light vL and a per-lane attenuation of the light's RGB value, so that
 * E = attenuation · colour. One function a light type; the shade kernel adds the BRDF. */

typedef struct {
    float3W vL;        /* unit direction toward the light */
    floatW attenuation; /* E = attenuation · light colour */
} Incident;

/* glTF KHR_lights_punctual range window: max(min(1 − (d/range)⁴, 1), 0); inv_range = 0 → 1. */
inline floatW range_window(floatW d, float inv_range) {
    floatW r = d * inv_range;
    floatW r2 = r * r;
    return clamp(1.0f - r2 * r2, 0.0f, 1.0f);
}

/* Point light: d = ‖P_L − P‖, vL = (P_L − P)/d, E = I/d² · window(d). */
inline Incident point_incident(float4 position_inv_range, float3W P) {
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

/* pbrt-v3 SpotLight::Falloff: 0 below cos(total width), 1 above cos(falloff start), δ⁴ between,
 * δ = (cosθ − cosT)/(cosF − cosT). cos_total = cosT, inv_band = 1/(cosF − cosT). */
inline floatW spot_falloff(floatW cos_theta, float cos_total, float inv_band) {
    floatW delta = clamp((cos_theta - cos_total) * inv_band, 0.0f, 1.0f);
    floatW d2 = delta * delta;
    return d2 * d2;
}

/* Spot light: a point light times the falloff of cosθ = (−vL)·normalize(D). */
inline Incident spot_incident(ClsSpotLight light, float3W P) {
    Incident in = point_incident(light.position_inv_range, P);
    floatW cos_theta = -(in.vL.x * light.direction.x + in.vL.y * light.direction.y +
                         in.vL.z * light.direction.z);
    in.attenuation *= spot_falloff(cos_theta, light.intensity.w, light.direction.w);
    return in;
}

/* Directional light: vL = −normalize(direction) (precomputed by the host), E = radiance. */
inline Incident directional_incident(ClsDirectionalLight light) {
    Incident in;
    in.vL.x = (floatW)light.to_light.x;
    in.vL.y = (floatW)light.to_light.y;
    in.vL.z = (floatW)light.to_light.z;
    in.attenuation = (floatW)1.0f;
    return in;
}
