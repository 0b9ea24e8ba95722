/* clshade — area light (SPEC §3.4): the device record and the kernel functions.
 * Packed by host/gpu/lights/area.cpp; the reference's own version: reference/lights/area.cpp;
 * the method and its formulas: docs/area_lights.md.
 *
 * An area light is not one direction vL: its loop (kernels/shade.cl, CLS_AREA_LIGHT_LOOP) asks
 * area_terms for the two integrals over the light's solid angle seen from P,
 *   diffuse  = ∫ max(0, N·ω) dω                      (Lambert's closed form, exact)
 *   specular = ∫ S(ω) dω                             (LTC, or the stratified estimator)
 * The LTC's base is w·(clamped cosine) + (1 − w)·(uniform hemisphere), both integrated in
 * closed form over the transformed, clipped polygon (docs/area_lights.md).
 * which multiply L_e (then Kd and Ks, as every light's sums do). */
#ifndef CLS_LIGHTS_AREA_H
#define CLS_LIGHTS_AREA_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#endif

#define CLS_AREA_MAX_VERTICES 16
#define CLS_AREA_LTC 0
#define CLS_AREA_SAMPLED 1

typedef struct {
    CLS_FLOAT4 header;   /* x: vertex count n (3…16); y: 1 two-sided, 0 one-sided; z: method
                          * (CLS_AREA_LTC, CLS_AREA_SAMPLED); w: "sampled"'s grid side k */
    CLS_FLOAT4 radiance; /* xyz: L_e (RGB); w: 1 for a rectangle (a k × k grid), 0 a polygon */
    CLS_FLOAT4 normal;   /* xyz: unit normal of the emitting side; w: normal · vertex 0 */
    CLS_FLOAT4 vertex[CLS_AREA_MAX_VERTICES]; /* xyz: world position, counter-clockwise seen
                                               * from the emitting side; w: 0 */
} ClsAreaLight;

#ifdef __OPENCL_C_VERSION__

/* Every function here is inlined into the light loop: PoCL's LLVM left area_terms and
 * area_clip_edge2 as calls, their float3W arguments and AreaClip state passed through the stack,
 * 70 % of area/16/kernel's time in the two (perf, docs/area_lights.md "Speed"). */
#define CLS_AREA_INLINE inline __attribute__((always_inline))

/* atan2(s, c) for s ≥ 0, in [0, π]: t = min/max of (s, |c|) in [0, 1], atan(t) by Abramowitz &
 * Stegun 4.4.49 (|error| ≤ 2e-8; in float ≤ 1.6e-7 relative, checked over [0, 1]), then the
 * octant. PoCL's atan2 on vectors is a library call per lane. (0, 0) gives 0. */
CLS_AREA_INLINE floatW area_atan2(floatW s, floatW c) {
    floatW ac = fabs(c);
    floatW mx = fmax(s, ac), mn = fmin(s, ac);
    floatW t = mn / fmax(mx, 1e-30f);
    floatW t2 = t * t;
    floatW r =
        t * (1.0f +
             t2 * (-0.3333314528f +
                   t2 * (0.1999355085f +
                         t2 * (-0.1420889944f +
                               t2 * (0.1065626393f +
                                     t2 * (-0.0752896400f +
                                           t2 * (0.0429096138f +
                                                 t2 * (-0.0161657367f + t2 * 0.0028662257f))))))));
    r = select(r, 1.5707963268f - r, s > ac);
    return select(r, 3.1415926536f - r, c < 0.0f);
}

/* One edge a → b of a polygon seen from the origin, in a frame whose z is the cosine's axis:
 * θ · (b × a).z / |b × a|, θ = atan2(|b × a|, a·b) the angle it subtends (no normalisation of a
 * or b needed; stable for short edges, where acos(a·b) is not). Half the sum over a closed
 * polygon is ∫ z dω over it, positive when it runs counter-clockwise seen from the origin. */
CLS_AREA_INLINE floatW area_edge(float3W a, float3W b) {
    floatW gx = b.y * a.z - b.z * a.y;
    floatW gy = b.z * a.x - b.x * a.z;
    floatW gz = b.x * a.y - b.y * a.x;
    floatW s2 = fmax(gx * gx + gy * gy + gz * gz, 1e-36f);
    floatW inv_s = rsqrtW(s2);
    return area_atan2(s2 * inv_s, dot3W(a, b)) * gz * inv_s;
}

/* The polygon clipped to z > 0, edge by edge as its vertices stream in: an edge above adds its
 * term, an edge crossing the horizon adds its part above and remembers where it left (exit) or
 * came back (entry); a convex polygon crosses at most once each way, and the horizon segment
 * exit → entry closes the clipped polygon (area_clip_close). A vertex at z = 0 counts as below. */
typedef struct {
    floatW sum;
    float3W exit, entry;
    intW crossed;
} AreaClip;

CLS_AREA_INLINE float3W area_lerp3(float3W a, float3W b, floatW t) {
    float3W c = {fma(t, b.x - a.x, a.x), fma(t, b.y - a.y, a.y), fma(t, b.z - a.z, a.z)};
    return c;
}
CLS_AREA_INLINE float3W area_select3(float3W a, float3W b, intW c) {
    float3W r = {select(a.x, b.x, c), select(a.y, b.y, c), select(a.z, b.z, c)};
    return r;
}

/* The edge's part above the horizon is *e0 → *e1 where *kept (lanes with none: *kept clear). */
CLS_AREA_INLINE void area_clip_edge(AreaClip* c, float3W a, float3W b, float3W* e0_out,
                                    float3W* e1_out, intW* kept) {
    intW ina = a.z > 0.0f, inb = b.z > 0.0f;
    intW cross = ina ^ inb;
    floatW t = a.z / select((floatW)1.0f, a.z - b.z, cross); /* in [0, 1] where it crosses */
    float3W h = area_lerp3(a, b, t);
    float3W e0 = area_select3(h, a, ina), e1 = area_select3(h, b, inb);
    *e0_out = e0;
    *e1_out = e1;
    *kept = ina | inb;
    c->sum += select((floatW)0.0f, area_edge(e0, e1), ina | inb);
    c->exit = area_select3(c->exit, h, ina & !inb);
    c->entry = area_select3(c->entry, h, inb & !ina);
    c->crossed |= ina & !inb;
}

/* atan2(y, x) over (−π, π]. */
CLS_AREA_INLINE floatW area_atan2_signed(floatW y, floatW x) {
    floatW r = area_atan2(fabs(y), x);
    return select(r, -r, y < 0.0f);
}

/* The same edge's share of the solid angle (the uniform part of the LTC's base): the signed
 * solid angle of the triangle (z, a, b) by Van Oosterom & Strackee (1983),
 * 2·atan2((b × a).z, |a||b| + a.z|b| + b.z|a| + a·b); summed over a closed polygon in z ≥ 0 it is
 * the polygon's solid angle, positive when it runs counter-clockwise seen from the origin. */
CLS_AREA_INLINE floatW area_edge_solid_angle(float3W a, float3W b) {
    floatW gz = b.x * a.y - b.y * a.x;
    floatW la2 = fmax(dot3W(a, a), 1e-36f), lb2 = fmax(dot3W(b, b), 1e-36f);
    floatW la = la2 * rsqrtW(la2), lb = lb2 * rsqrtW(lb2);
    floatW den = la * lb + a.z * lb + b.z * la + dot3W(a, b);
    return 2.0f * area_atan2_signed(gz, den);
}

/* The LTC's clip, of the polygon already clipped to N's horizon and taken through M⁻¹, to the
 * distribution's own horizon: as area_clip_edge, summing the clamped cosine's and the solid
 * angle's edge terms (uniform = the second sum). Its edges may come in any order (the first
 * clip's closing segment comes last): a convex polygon still leaves and re-enters once. */
typedef struct {
    AreaClip cosine;
    floatW uniform;
} AreaClip2;

CLS_AREA_INLINE void area_clip_edge2(AreaClip2* c, float3W a, float3W b) {
    intW ina = a.z > 0.0f, inb = b.z > 0.0f;
    intW cross = ina ^ inb;
    floatW t = a.z / select((floatW)1.0f, a.z - b.z, cross);
    float3W h = area_lerp3(a, b, t);
    float3W e0 = area_select3(h, a, ina), e1 = area_select3(h, b, inb);
    intW any = ina | inb;
    c->cosine.sum += select((floatW)0.0f, area_edge(e0, e1), any);
    c->uniform += select((floatW)0.0f, area_edge_solid_angle(e0, e1), any);
    c->cosine.exit = area_select3(c->cosine.exit, h, ina & !inb);
    c->cosine.entry = area_select3(c->cosine.entry, h, inb & !ina);
    c->cosine.crossed |= ina & !inb;
}

CLS_AREA_INLINE floatW area_clip_close(AreaClip* c) {
    return c->sum + select((floatW)0.0f, area_edge(c->exit, c->entry), c->crossed);
}

CLS_AREA_INLINE AreaClip area_clip_start(void) {
    AreaClip c;
    c.sum = (floatW)0.0f;
    c.exit.x = c.exit.y = c.exit.z = (floatW)0.0f;
    c.entry = c.exit;
    c.crossed = (intW)0;
    return c;
}

/* What every area light of a pixel shares: the shading frame (x toward V's part perpendicular to
 * N, y = N × x, z = N) and the LTC table's entry for (Ns, N·V): M⁻¹ = [[a,0,b],[0,c,0],[d,0,1]],
 * norm, w and k (the weight of N's own clamped cosine), bilinear in x = log2(1 + Ns) and
 * u = sqrt(1 − N·V), clamped (kernels/ltc_table.h). */
typedef struct {
    float3W x, y;
    floatW a, b, c, norm, w, d, k;
} area_pixel_t;

CLS_AREA_INLINE area_pixel_t area_pixel(float3W N, float3W V, floatW NoV, floatW Ns) {
    area_pixel_t px;
    float3W t = {V.x - N.x * NoV, V.y - N.y * NoV, V.z - N.z * NoV};
    floatW l2 = dot3W(t, t);
    intW tangent = l2 > 1e-8f; /* |t| > 1e-4: else V ≈ N, the lobe is round, any x will do */
    floatW inv = rsqrtW(fmax(l2, 1e-30f));
    /* the fallback: x ⟂ N from the axis of N's smallest component */
    floatW ax = fabs(N.x), ay = fabs(N.y), az = fabs(N.z);
    intW use_x = (ax <= ay) & (ax <= az), use_y = !use_x & (ay <= az);
    float3W axis = {select((floatW)0.0f, (floatW)1.0f, use_x),
                    select((floatW)0.0f, (floatW)1.0f, use_y),
                    select((floatW)0.0f, (floatW)1.0f, !use_x & !use_y)};
    float3W f = {axis.y * N.z - axis.z * N.y, axis.z * N.x - axis.x * N.z,
                 axis.x * N.y - axis.y * N.x};
    floatW finv = rsqrtW(fmax(dot3W(f, f), 1e-30f));
    float3W tn = {t.x * inv, t.y * inv, t.z * inv};
    float3W fn = {f.x * finv, f.y * finv, f.z * finv};
    px.x = area_select3(fn, tn, tangent);
    px.y.x = N.y * px.x.z - N.z * px.x.y;
    px.y.y = N.z * px.x.x - N.x * px.x.z;
    px.y.z = N.x * px.x.y - N.y * px.x.x;

    /* the table, one lane at a time (a gather) */
    floatW fx =
        clamp(log2(1.0f + fmax(Ns, 0.0f)) * ((float)(CLS_LTC_NS - 1) / log2(1.0f + CLS_LTC_NS_MAX)),
              0.0f, (float)(CLS_LTC_NS - 1));
    floatW fy = clamp(sqrt(fmax(1.0f - NoV, 0.0f)) * (float)(CLS_LTC_NV - 1), 0.0f,
                      (float)(CLS_LTC_NV - 1));
    float lx[CLS_W], ly[CLS_W], oa[CLS_W], ob[CLS_W], oc[CLS_W], on[CLS_W], ow[CLS_W], od[CLS_W],
        ok[CLS_W];
    vstoreW(fx, 0, lx);
    vstoreW(fy, 0, ly);
#ifdef CLS_SPECULAR_PHONG
    __constant const float* table = cls_ltc_phong;
#else
    __constant const float* table = cls_ltc_blinn_phong;
#endif
    for (int k = 0; k < CLS_W; ++k) {
        int i0 = min((int)lx[k], CLS_LTC_NS - 2), j0 = min((int)ly[k], CLS_LTC_NV - 2);
        float tx = lx[k] - (float)i0, ty = ly[k] - (float)j0;
        __constant const float* p00 = table + (i0 * CLS_LTC_NV + j0) * 8;
        __constant const float* p10 = p00 + CLS_LTC_NV * 8;
        /* an entry is two float4s: (a, b, c, norm) and (w, d, k, 0); its column neighbour 8 on */
        float4 e00 = vload4(0, p00), e01 = vload4(2, p00);
        float4 e10 = vload4(0, p10), e11 = vload4(2, p10);
        float4 f00 = vload4(1, p00), f01 = vload4(3, p00);
        float4 f10 = vload4(1, p10), f11 = vload4(3, p10);
        float4 e =
            (1.0f - tx) * ((1.0f - ty) * e00 + ty * e01) + tx * ((1.0f - ty) * e10 + ty * e11);
        float4 f =
            (1.0f - tx) * ((1.0f - ty) * f00 + ty * f01) + tx * ((1.0f - ty) * f10 + ty * f11);
        oa[k] = e.x;
        ob[k] = e.y;
        oc[k] = e.z;
        on[k] = e.w;
        ow[k] = f.x;
        od[k] = f.y;
        ok[k] = f.z;
    }
    px.a = vloadW(0, oa);
    px.b = vloadW(0, ob);
    px.c = vloadW(0, oc);
    px.norm = vloadW(0, on);
    px.w = vloadW(0, ow);
    px.d = vloadW(0, od);
    px.k = vloadW(0, ok);
    return px;
}

/* v through M⁻¹; lanes where `kept` is clear get a point below the distribution's horizon, so
 * their (empty) edge adds nothing to the second clip and crosses nothing. */
CLS_AREA_INLINE float3W area_ltc_point(area_pixel_t px, float3W v, intW kept) {
    float3W s = {fma(px.a, v.x, px.b * v.z), px.c * v.y, fma(px.d, v.x, v.z)};
    s.z = select((floatW)-1.0f, s.z, kept);
    return s;
}

typedef struct {
    floatW diffuse, specular; /* ∫ max(0, N·ω) dω and ∫ S dω over the light */
} AreaTerms;

/* The stratified estimator's sum over one parallelogram or triangle's k² points (docs: grid
 * centres of a parallelogram o + [0,1]²·(e1, e2); centroids of a triangle o + (e1, e2)'s k²
 * similar sub-triangles), each of area `da`: Σ da · S(ω_j) |n·d_j| / |d_j|³, d_j = X_j − P. */
CLS_AREA_INLINE floatW area_sample_point(float3 X, float3 n, float da, float3W P, float3W N,
                                         float3W V, floatW NoV, floatW Ns) {
    float3W d = {X.x - P.x, X.y - P.y, X.z - P.z};
    floatW inv = rsqrtW(fmax(dot3W(d, d), 1e-30f));
    float3W w = {d.x * inv, d.y * inv, d.z * inv};
    floatW NoL = dot3W(N, w);
    floatW S = specular_term(V, w, NoL, NoL > 0.0f, NoV, dot3W(V, w), Ns);
    floatW cos_l = fabs(n.x * w.x + n.y * w.y + n.z * w.z);
    return S * (da * cos_l * inv * inv);
}

CLS_AREA_INLINE floatW area_sampled(ClsAreaLight light, float3W P, float3W N, float3W V, floatW NoV,
                                    floatW Ns) {
    int n = (int)light.header.x, k = (int)light.header.w;
    float3 nrm = light.normal.xyz;
    float inv_k = 1.0f / (float)k;
    floatW sum = (floatW)0.0f;
    float3 o = light.vertex[0].xyz;
    if (light.radiance.w != 0.0f) { /* a rectangle: the k × k grid's cell centres */
        float3 e1 = light.vertex[1].xyz - o, e2 = light.vertex[3].xyz - o;
        float da = length(cross(e1, e2)) * inv_k * inv_k;
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j) {
                float3 X = o + e1 * (((float)i + 0.5f) * inv_k) + e2 * (((float)j + 0.5f) * inv_k);
                sum += area_sample_point(X, nrm, da, P, N, V, NoV, Ns);
            }
        return sum;
    }
    for (int t = 0; t + 2 < n; ++t) { /* a polygon: its fan triangles' sub-triangle centroids */
        float3 e1 = light.vertex[t + 1].xyz - o, e2 = light.vertex[t + 2].xyz - o;
        float da = 0.5f * length(cross(e1, e2)) * inv_k * inv_k;
        for (int i = 0; i < k; ++i)
            for (int j = 0; i + j < k; ++j) {
                float3 X = o + e1 * (((float)i + 1.0f / 3.0f) * inv_k) +
                           e2 * (((float)j + 1.0f / 3.0f) * inv_k);
                sum += area_sample_point(X, nrm, da, P, N, V, NoV, Ns);
                if (i + j + 1 < k) {
                    float3 Y = o + e1 * (((float)i + 2.0f / 3.0f) * inv_k) +
                               e2 * (((float)j + 2.0f / 3.0f) * inv_k);
                    sum += area_sample_point(Y, nrm, da, P, N, V, NoV, Ns);
                }
            }
    }
    return sum;
}

CLS_AREA_INLINE AreaTerms area_terms(ClsAreaLight light, float3W P, float3W N, float3W V,
                                     floatW NoV, floatW Ns, area_pixel_t px) {
    /* Which side P sees: in front of the plane, or behind it for a two-sided light; in the
     * plane the light is edge-on and gives nothing. orient: the edge sums' sign from there. */
    floatW side =
        light.normal.x * P.x + light.normal.y * P.y + light.normal.z * P.z - light.normal.w;
    intW front = side > 0.0f;
    intW seen = front;
    if (light.header.y != 0.0f) seen |= side < 0.0f; /* two-sided: uniform branch */
    floatW orient = select((floatW)-1.0f, (floatW)1.0f, front);
    int n = (int)light.header.x;
    int ltc = light.header.z == (float)CLS_AREA_LTC;

    AreaClip cd = area_clip_start();
    AreaClip2 cs;
    cs.cosine = area_clip_start();
    cs.uniform = (floatW)0.0f;
    float3W lp;
    for (int i = 0; i <= n; ++i) {
        float4 X = light.vertex[i < n ? i : 0];
        float3W d = {X.x - P.x, X.y - P.y, X.z - P.z};
        /* the vertex in the shading frame (z = N) */
        float3W l = {dot3W(px.x, d), dot3W(px.y, d), dot3W(N, d)};
        if (i > 0) {
            /* clipped to N's horizon; its part above, through M⁻¹, to the LTC's own clip */
            float3W e0, e1;
            intW kept;
            area_clip_edge(&cd, lp, l, &e0, &e1, &kept);
            if (ltc)
                area_clip_edge2(&cs, area_ltc_point(px, e0, kept), area_ltc_point(px, e1, kept));
        }
        lp = l;
    }
    /* the first clip's horizon segment, exit → entry, closes its polygon (none where no lane's
     * polygon crossed N's horizon: often the whole work-item, so the test is worth its branch) */
    if (ltc && anyW(cd.crossed))
        area_clip_edge2(&cs, area_ltc_point(px, cd.exit, cd.crossed),
                        area_ltc_point(px, cd.entry, cd.crossed));
    AreaTerms t;
    t.diffuse = select((floatW)0.0f, fmax(0.5f * orient * area_clip_close(&cd), 0.0f), seen);
    if (ltc) {
        /* ∫ D over the polygon = w·(∫ z dω)/π + (1 − w)·Ω/(2π) of M⁻¹·polygon clipped */
        floatW closing =
            select((floatW)0.0f, area_edge_solid_angle(cs.cosine.exit, cs.cosine.entry),
                   cs.cosine.crossed);
        floatW I = 0.5f * area_clip_close(&cs.cosine);
        floatW omega = cs.uniform + closing;
        floatW D = px.w * I * 0.3183098862f + (1.0f - px.w) * omega * 0.1591549431f;
        /* plus N's own clamped cosine, untransformed: k · the diffuse integral */
        t.specular =
            select((floatW)0.0f, fma(px.k, t.diffuse, px.norm * fmax(orient * D, 0.0f)), seen);
    } else {
        t.specular = select((floatW)0.0f, area_sampled(light, P, N, V, NoV, Ns), seen);
    }
    return t;
}

#endif
#endif /* CLS_LIGHTS_AREA_H */
