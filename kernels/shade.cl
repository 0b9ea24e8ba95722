/* clshade — shade: shading points × lights -> linear RGB (SPEC §3.2).
 *
 * Each work-item shades CLS_W consecutive shading points held in vectors; every light is
 * uniform across the lanes and is read once per work-item. Two kernels share one body
 * (shade_points): shade_frame resolves its W points itself (resolve.cl's functions) into private
 * memory and shades them there, so a frame's G-buffer never goes through memory (AOV planes are
 * written only when asked); shade reads a G-buffer that resolve wrote (tests, benchmarks). L =
 * Ka∘Ia + Ke + Σ E∘(Kd·max(0,N·vL)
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

/* The main loop visits each light type's records in blocks of CLS_NEAR_BLOCK and notes, up to
 * CLS_NEAR_MAX of them, the blocks where some lane's N·vL fell inside CLS_SIGN_BAND; the second
 * pass visits only those blocks, or, past CLS_NEAR_MAX, every record again. With thousands of
 * lights most work-items have such a light (16 lanes × 4096 lights × ~1e-5), and a second pass
 * over every light cost 16% of the point/4096 benchmark (docs/performance.md, "Round 2 on an AMD
 * Zen 2"). A block, not a light: the test (a reduction across the lanes) once a block costs
 * nothing; once a light it cost 10%. */
#define CLS_NEAR_BLOCK 32
#define CLS_NEAR_MAX 8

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

/* The kernel's light arguments, for each type of CLS_LIGHT_TYPES: its record array and length,
 * and its culled light lists (SPEC §3.7, docs/design.md "Light culling"). With `culled` set, work-
 * item g visits only records index[ranges[g].x … ranges[g].x + ranges[g].y − 1], in increasing
 * order: the host has dropped exactly the lights whose contribution is 0 for all of g's points
 * (beyond their range, outside their cone), so the sums are the same bits as over every record.
 * With `culled` clear (a type that is never culled, or "light_culling": "off") it visits every
 * record, as the brute-force path always has. */
#define CLS_LIGHT_ARGS(name, Record)                                             \
    __global const Record *name##_lights, uint name##_count, uint name##_culled, \
        __global const uint *name##_index, __global const uint2 *name##_ranges,

/* The visits of work-item g: positions [CLS_VISITS_BEGIN, CLS_VISITS_END) of its culled list,
 * or of the records. */
#define CLS_VISITS_BEGIN(name) (name##_culled ? name##_ranges[g].x : 0u)
#define CLS_VISITS_END(name) \
    (name##_culled ? name##_ranges[g].x + name##_ranges[g].y : name##_count)

/* The visits at positions [from, to): `body` sees the position as `at`, the record as `light`.
 * `unroll` is CLS_UNROLL_2 or CLS_UNROLL_NONE, for the brute-force records and the culled lists
 * alike. The main loop is unrolled twice: two lights' work side by side gives the out-of-order
 * core independent chains (brute force: +7% to +23% on the light-loop benchmarks on an AMD Zen 2;
 * culled lists: within the noise, −3% to −6% of lights/<n>/culled's shade_ms); the order of the
 * sums is unchanged. The rare correction loop is not: unrolled, it added a third to the kernel's
 * build time and nothing to its speed. */
#define CLS_UNROLL_2 _Pragma("unroll 2")
#define CLS_UNROLL_NONE
#define CLS_FOR_LIGHTS_IN(name, Record, from, to, unroll, body) \
    {                                                           \
        const uint at_end = (to);                               \
        if (name##_culled) {                                    \
            unroll for (uint at = (from); at < at_end; ++at) {  \
                Record light = name##_lights[name##_index[at]]; \
                body                                            \
            }                                                   \
        } else {                                                \
            unroll for (uint at = (from); at < at_end; ++at) {  \
                Record light = name##_lights[at];               \
                body                                            \
            }                                                   \
        }                                                       \
    }

/* Every visit of work-item g. */
#define CLS_FOR_EACH_LIGHT(name, Record, body)                                                     \
    CLS_FOR_LIGHTS_IN(name, Record, CLS_VISITS_BEGIN(name), CLS_VISITS_END(name), CLS_UNROLL_NONE, \
                      body)

/* A shadowed light's visibility (kernels/shadow.h) multiplies its attenuation; the slot is
 * uniform across the lanes, so an unshadowed light pays one compare. The lookup is skipped where
 * no lane of `need` has a nonzero attenuation: there E·V = E = 0 whatever V (V is finite, in
 * [0, 1]), and the lanes outside `need` are ones the caller adds nothing for (N·vL ≤ 0 in the
 * main loop, not near in the correction loop), so the sums are the same bits either way. */
#define CLS_APPLY_SHADOW(name, light, in, need)                      \
    {                                                                \
        float slot = name##_shadow(light);                           \
        if (slot != 0.0f && anyW((need) & (in.attenuation != 0.0f))) \
            in.attenuation *= shadow_visibility(sh, slot, in.vL);    \
    }

/* One light's part of the main loop: its E·max(0,N·vL) and E·S added to the sums; `near` gains
 * the lanes where its N·vL is within CLS_SIGN_BAND of 0. */
#define CLS_LIGHT_BODY(name)                      \
    Incident in = name##_incident(light, P);      \
    floatW NoL = dot3W(N, in.vL);                 \
    CLS_APPLY_SHADOW(name, light, in, NoL > 0.0f) \
    near |= fabs(NoL) < CLS_SIGN_BAND;            \
    add_light(&sum, in, NoL, NoL > 0.0f, name##_colour(light), V, NoV, Ns);

/* One light type's loop: every record it visits adds its E·max(0,N·vL) and E·S to the sums, a
 * block at a time; a block where some lane was near is noted (its first position). */
#define CLS_LIGHT_LOOP(name, Record)                                                               \
    {                                                                                              \
        const uint end = CLS_VISITS_END(name);                                                     \
        for (uint block = CLS_VISITS_BEGIN(name); block < end; block += CLS_NEAR_BLOCK) {          \
            intW near = (intW)0;                                                                   \
            CLS_FOR_LIGHTS_IN(name, Record, block, min(block + CLS_NEAR_BLOCK, end), CLS_UNROLL_2, \
                              CLS_LIGHT_BODY(name))                                                \
            if (anyW(near)) {                                                                      \
                if (name##_near_n < CLS_NEAR_MAX) name##_near_at[name##_near_n] = block;           \
                ++name##_near_n;                                                                   \
            }                                                                                      \
        }                                                                                          \
    }

/* An area type's loop (CLS_AREA_LIGHT_TYPES): what every light of the type shares at a pixel
 * (name##_pixel: the shading frame and the LTC entry) once, then each light's diffuse and specular
 * integrals times its L_e. */
#define CLS_AREA_LIGHT_LOOP(name, Record)                            \
    if (name##_count > 0) {                                          \
        name##_pixel_t px = name##_pixel(N, V, NoV, Ns);             \
        for (uint l = 0; l < name##_count; ++l) {                    \
            Record light = name##_lights[l];                         \
            AreaTerms t = name##_terms(light, P, N, V, NoV, Ns, px); \
            float4 Le = light.radiance;                              \
            sum.diffuse.x += t.diffuse * Le.x;                       \
            sum.diffuse.y += t.diffuse * Le.y;                       \
            sum.diffuse.z += t.diffuse * Le.z;                       \
            sum.specular.x += t.specular * Le.x;                     \
            sum.specular.y += t.specular * Le.y;                     \
            sum.specular.z += t.specular * Le.z;                     \
        }                                                            \
    }

/* One light's part of the correction loop (CLS_FP64): where the double sign of N·vL differs
 * from the float one, that light's E·S moves in or out of the sum. */
#define CLS_LIGHT_CORRECTION_BODY(name)                                                            \
    Incident in = name##_incident(light, P);                                                       \
    floatW NoL = dot3W(N, in.vL);                                                                  \
    intW near = fabs(NoL) < CLS_SIGN_BAND;                                                         \
    if (anyW(near)) {                                                                              \
        CLS_APPLY_SHADOW(name, light, in, near)                                                    \
        correct_sign(&sum, in, NoL, near, name##_lit_precise(light, pts), name##_colour(light), V, \
                     NoV, Ns);                                                                     \
    }

/* The same type's correction loop: over the blocks its main loop noted, in order, or, past
 * CLS_NEAR_MAX of them, over every record it visited. A block it did not note has no lane near,
 * where correct_sign adds nothing: either way the same sums, bit for bit. */
#define CLS_LIGHT_CORRECTION_LOOP(name, Record)                                      \
    if (st->name##_near_n > CLS_NEAR_MAX) {                                          \
        CLS_FOR_EACH_LIGHT(name, Record, CLS_LIGHT_CORRECTION_BODY(name))            \
    } else {                                                                         \
        const uint end = CLS_VISITS_END(name);                                       \
        for (uint i = 0; i < min(st->name##_near_n, (uint)CLS_NEAR_MAX); ++i) {      \
            const uint noted = st->name##_near_at[i];                                \
            CLS_FOR_LIGHTS_IN(name, Record, noted, min(noted + CLS_NEAR_BLOCK, end), \
                              CLS_UNROLL_NONE, CLS_LIGHT_CORRECTION_BODY(name))      \
        }                                                                            \
    }

/* A type's near blocks: how many (may exceed CLS_NEAR_MAX) and the first CLS_NEAR_MAX. */
#define CLS_NEAR_FIELDS(name, Record) \
    uint name##_near_n;               \
    uint name##_near_at[CLS_NEAR_MAX];
#define CLS_NEAR_LOCALS(name, Record) \
    uint name##_near_n = 0;           \
    uint name##_near_at[CLS_NEAR_MAX];
#define CLS_NEAR_STORE(name, Record)                                  \
    st->name##_near_n = name##_near_n;                                \
    for (uint i = 0; i < min(name##_near_n, (uint)CLS_NEAR_MAX); ++i) \
        st->name##_near_at[i] = name##_near_at[i];
#define CLS_NEAR_COUNT(name, Record) +st->name##_near_n

/* Arguments that pass each type's records, count and lists on to the shading steps. */
#define CLS_LIGHT_PASS(name, Record) \
    name##_lights, name##_count, name##_culled, name##_index, name##_ranges,

/* The W points being shaded, between the light loops and the final sum. */
typedef struct {
    float3W P, N, V;
    floatW Ns, NoV;
    LightSums sum;
    CLS_DIRECTION_LIGHT_TYPES(CLS_NEAR_FIELDS) /* blocks where some lane's N·vL came near 0 */
} ShadeState;

#define PLANE(p) vloadW(0, pts + (p)*CLS_W)

/* Every light's E·max(0,N·vL) and E·S of the W points in `pts` (private: plane p of lane k at
 * pts[p·CLS_W + k]), with the float sign of N·vL. */
inline void shade_lights(const float* pts, uint g,
                         CLS_LIGHT_TYPES(CLS_LIGHT_ARGS) const ShadowInputs* sh, ShadeState* st) {
    float3W P = {PLANE(CLS_PLANE_PX), PLANE(CLS_PLANE_PY), PLANE(CLS_PLANE_PZ)};
    float3W N = {PLANE(CLS_PLANE_NX), PLANE(CLS_PLANE_NY), PLANE(CLS_PLANE_NZ)};
    float3W V = {PLANE(CLS_PLANE_VX), PLANE(CLS_PLANE_VY), PLANE(CLS_PLANE_VZ)};
    floatW Ns = PLANE(CLS_PLANE_NS);
    floatW NoV = dot3W(N, V);
    LightSums sum = {{(floatW)0.0f, (floatW)0.0f, (floatW)0.0f},
                     {(floatW)0.0f, (floatW)0.0f, (floatW)0.0f}};
    CLS_DIRECTION_LIGHT_TYPES(CLS_NEAR_LOCALS)
    CLS_DIRECTION_LIGHT_TYPES(CLS_LIGHT_LOOP)
    CLS_AREA_LIGHT_TYPES(CLS_AREA_LIGHT_LOOP)
    st->P = P, st->N = N, st->V = V, st->Ns = Ns, st->NoV = NoV;
    st->sum = sum;
    CLS_DIRECTION_LIGHT_TYPES(CLS_NEAR_STORE)
}

/* The rare second pass (CLS_FP64; a work-item whose lanes came within rounding of a
 * terminator): the lights again, the sign decisions fixed from pts' double residuals. Kept out
 * of the main loops, where a branch would cost 2×. Then L, R G B. */
inline void shade_finish(const float* pts, uint g,
                         CLS_LIGHT_TYPES(CLS_LIGHT_ARGS) const ShadowInputs* sh, ShadeState* st,
                         floatW* out_r, floatW* out_g, floatW* out_b) {
    float3W P = st->P, N = st->N, V = st->V;
    floatW Ns = st->Ns, NoV = st->NoV;
    LightSums sum = st->sum;
#ifdef CLS_FP64
    if (0 CLS_DIRECTION_LIGHT_TYPES(CLS_NEAR_COUNT) > 0) {
        CLS_DIRECTION_LIGHT_TYPES(CLS_LIGHT_CORRECTION_LOOP)
    }
#endif
    /* illum 0: L = Kd, no lighting; otherwise the light-independent base plus
     * Kd∘Σ E·max(0,N·vL) + Ks∘Σ E·S. */
    float3W Kd = {PLANE(CLS_PLANE_KDR), PLANE(CLS_PLANE_KDG), PLANE(CLS_PLANE_KDB)};
    float3W Ks = {PLANE(CLS_PLANE_KSR), PLANE(CLS_PLANE_KSG), PLANE(CLS_PLANE_KSB)};
    intW unlit = PLANE(CLS_PLANE_UNLIT) != 0.0f;
    floatW r = PLANE(CLS_PLANE_BASER) + Kd.x * sum.diffuse.x + Ks.x * sum.specular.x;
    floatW gr = PLANE(CLS_PLANE_BASEG) + Kd.y * sum.diffuse.y + Ks.y * sum.specular.y;
    floatW b = PLANE(CLS_PLANE_BASEB) + Kd.z * sum.diffuse.z + Ks.z * sum.specular.z;
    *out_r = select(r, Kd.x, unlit);
    *out_g = select(gr, Kd.y, unlit);
    *out_b = select(b, Kd.z, unlit);
}

/* The shadow lookups' P and N (kernels/shadow.h): in double from pts' residual planes where the
 * device has doubles; filled only when some light is shadowed. */
inline ShadowInputs shadow_inputs(const float* pts, __global const ClsShadowMap* maps,
                                  uint map_count, __global const float* texels) {
    ShadowInputs sh;
    sh.maps = maps;
    sh.texels = texels;
    if (map_count > 0) {
#ifdef CLS_FP64
        double3W P = load_precise(pts, CLS_PLANE_PX, CLS_PLANE_PX_LO);
        double3W N = load_precise(pts, CLS_PLANE_NX, CLS_PLANE_NX_LO);
#else
        float3W P = {PLANE(CLS_PLANE_PX), PLANE(CLS_PLANE_PY), PLANE(CLS_PLANE_PZ)};
        float3W N = {PLANE(CLS_PLANE_NX), PLANE(CLS_PLANE_NY), PLANE(CLS_PLANE_NZ)};
#endif
        sh.P.x = P.x, sh.P.y = P.y, sh.P.z = P.z;
        sh.N.x = N.x, sh.N.y = N.y, sh.N.z = N.z;
    }
    return sh;
}

/* The shadow-map arguments of both kernels, after the lights'. */
#define CLS_SHADOW_ARGS                                              \
    __global const ClsShadowMap *shadow_maps, uint shadow_map_count, \
        __global const float *shadow_texels

/* The G-buffer path: points g·W … g·W+W−1 of a G-buffer that resolve wrote. */
__kernel void shade(__global const float* gbuf, uint stride,
                    CLS_LIGHT_TYPES(CLS_LIGHT_ARGS) CLS_SHADOW_ARGS,
                    __global float* out /* 3 planes of `stride` floats: R, G, B */) {
    uint g = get_global_id(0); /* points g·W … g·W+W−1 */
    if (g * CLS_W >= stride) return;
    float pts[CLS_PLANE_COUNT * CLS_W];
    for (int p = 0; p < CLS_PLANE_COUNT; ++p)
        vstoreW(vloadW(g, gbuf + p * stride), 0, pts + p * CLS_W);
    ShadowInputs sh = shadow_inputs(pts, shadow_maps, shadow_map_count, shadow_texels);
    ShadeState st;
    shade_lights(pts, g, CLS_LIGHT_TYPES(CLS_LIGHT_PASS) & sh, &st);
    floatW r, gr, b;
    shade_finish(pts, g, CLS_LIGHT_TYPES(CLS_LIGHT_PASS) & sh, &st, &r, &gr, &b);
    vstoreW(r, g, out);
    vstoreW(gr, g, out + stride);
    vstoreW(b, g, out + 2 * stride);
}

/* Resolve's lanes: double where the device has it (as resolve_geometry), else float. A
 * comparison of two realW gives the mask type `?:` takes with realW operands. */
#ifdef CLS_FP64
typedef doubleW realW;
#define convert_realW(x) convert_doubleW(x)
#else
typedef floatW realW;
#define convert_realW(x) (x)
#endif

typedef struct {
    realW x, y, z;
} real3W;

inline realW dot3R(real3W a, real3W b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

inline real3W cross3R(real3W a, real3W b) {
    real3W r = {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    return r;
}

/* a / ‖a‖ per lane. */
inline real3W normalize3R(real3W a) {
    realW inv = (real)1 / sqrt(dot3R(a, a));
    real3W r = {a.x * inv, a.y * inv, a.z * inv};
    return r;
}

/* Lanes of plane `hi` take v's float, of plane `lo` its residual (value − that float). */
inline void put_split_lanes(float* pts, int hi, int lo, realW v) {
#ifdef CLS_FP64
    floatW f = convert_floatW(v);
    vstoreW(f, 0, pts + hi * CLS_W);
    vstoreW(convert_floatW(v - convert_doubleW(f)), 0, pts + lo * CLS_W);
#else
    vstoreW(v, 0, pts + hi * CLS_W);
    vstoreW((floatW)0.0f, 0, pts + lo * CLS_W);
#endif
}

/* The frame path: resolve (SPEC §3.1) and shade points g·W … g·W+W−1 of a band's compacted
 * point list, the planes held in private memory. Resolve runs W lanes wide: each lane's pixel
 * centre and triangle are gathered, then the camera ray, Möller–Trumbore, the interpolated normal
 * and the two-sided flip run as vectors, in double where the device has it — resolve_geometry's
 * algebra, so the G-buffer path's values to rounding, residual planes included. Padding lanes
 * repeat the last point (count ≥ 1); their results are ignored. The first `stored_planes` planes
 * are stored to `aov` in the G-buffer layout: 0, the AOVs' CLS_PLANE_AOV_COUNT for --aov, or all
 * CLS_PLANE_COUNT (tests read the residuals). */
__kernel void shade_frame(__global const uint* pixels,     /* pixel index (y·W + x) per point */
                          __global const uint* prims,      /* triangle index per point */
                          uint count,                      /* points (≥ 1); [count, stride) pad */
                          __global const float* positions, /* xyz per vertex */
                          __global const float* normals,   /* xyz per normal */
                          __global const uint* triangles,  /* CLS_TRI_UINTS a triangle */
                          __global const ClsMaterial* materials, ClsCamera camera,
                          ClsSceneConstants constants,
                          CLS_LIGHT_TYPES(CLS_LIGHT_ARGS) CLS_SHADOW_ARGS,
                          __global float* out, /* 3 planes of `stride` floats: R, G, B */
                          __global float* aov, uint stored_planes, uint stride) {
    uint g = get_global_id(0);
    if (g * CLS_W >= stride) return;
    float pts[CLS_PLANE_COUNT * CLS_W];
    /* Gathered per lane: the pixel centre, the triangle's vertices and normals. */
    float v[9][CLS_W], n[9][CLS_W], has_normals[CLS_W];
    int width = (int)camera.eye.w;
    float inv_width = 1.0f / camera.eye.w;
    /* The lanes' pixels: one vector load where the work-item's points are all real, else each
     * lane's (padding lanes repeat the last point). */
    intW pixel;
#if CLS_W == 1
    pixel = (int)pixels[min(g, count - 1)];
#else
    if ((g + 1) * CLS_W <= count) {
        pixel = as_intW(vloadW(g, pixels));
    } else {
        int lane_pixels[CLS_W];
        for (int k = 0; k < CLS_W; ++k) lane_pixels[k] = (int)pixels[min(g * CLS_W + k, count - 1)];
        pixel = vloadW(0, lane_pixels);
    }
#endif
    /* pixel = y·width + x without an integer divide, as vectors: y from the float quotient, then
     * one step either way (it is off by at most one: a pixel index ≥ 2^24, where float rounds it,
     * comes with width ≥ 1024 by SPEC §2's 64 Mpixel limit). */
    intW py = convert_intW(convert_floatW(pixel) * inv_width);
    intW px = pixel - py * width;
    py = select(py, py - 1, px < 0);
    px = select(px, px + width, px < 0);
    py = select(py, py + 1, px >= width);
    px = select(px, px - width, px >= width);
    floatW cxW = convert_floatW(px) + 0.5f, cyW = convert_floatW(py) + 0.5f;
    /* A work-item whose lanes all show one triangle (most: a triangle covers tens of pixels)
     * gathers lane 0 only and broadcasts it below: the same values as lane by lane. */
    bool one_triangle = false;
    uint prim0 = prims[min(g * CLS_W, count - 1)];
#if CLS_W > 1
    if ((g + 1) * CLS_W <= count) one_triangle = !anyW(as_intW(vloadW(g, prims)) != (int)prim0);
#endif
    for (int k = 0; k < (one_triangle ? 1 : CLS_W); ++k) {
        uint i = min(g * CLS_W + k, count - 1);
        __global const uint* tri = triangles + CLS_TRI_UINTS * prims[i];
        for (int c = 0; c < 3; ++c) {
            uint vi = tri[CLS_TRI_V0 + c];
            v[3 * c][k] = positions[3 * vi];
            v[3 * c + 1][k] = positions[3 * vi + 1];
            v[3 * c + 2][k] = positions[3 * vi + 2];
        }
        uint n0 = tri[CLS_TRI_N0];
        bool smooth = n0 != CLS_TRI_NO_NORMAL;
        has_normals[k] = smooth ? 1.0f : 0.0f;
        for (int c = 0; c < 3; ++c) {
            uint ni = smooth ? tri[CLS_TRI_N0 + c] : 0;
            n[3 * c][k] = smooth ? normals[3 * ni] : 0.0f;
            n[3 * c + 1][k] = smooth ? normals[3 * ni + 1] : 0.0f;
            n[3 * c + 2][k] = smooth ? normals[3 * ni + 2] : 0.0f;
        }
        MaterialValues m = resolve_material_values(prims[i], triangles, materials, constants);
        pts[CLS_PLANE_KDR * CLS_W + k] = m.Kd.x;
        pts[CLS_PLANE_KDG * CLS_W + k] = m.Kd.y;
        pts[CLS_PLANE_KDB * CLS_W + k] = m.Kd.z;
        pts[CLS_PLANE_KSR * CLS_W + k] = m.Ks.x;
        pts[CLS_PLANE_KSG * CLS_W + k] = m.Ks.y;
        pts[CLS_PLANE_KSB * CLS_W + k] = m.Ks.z;
        pts[CLS_PLANE_NS * CLS_W + k] = m.Ns;
        pts[CLS_PLANE_BASER * CLS_W + k] = m.base.x;
        pts[CLS_PLANE_BASEG * CLS_W + k] = m.base.y;
        pts[CLS_PLANE_BASEB * CLS_W + k] = m.base.z;
        pts[CLS_PLANE_UNLIT * CLS_W + k] = m.unlit;
        pts[CLS_PLANE_KAR * CLS_W + k] = m.Ka.x;
        pts[CLS_PLANE_KAG * CLS_W + k] = m.Ka.y;
        pts[CLS_PLANE_KAB * CLS_W + k] = m.Ka.z;
        pts[CLS_PLANE_U * CLS_W + k] = 0.0f; /* no texture coordinates on this path */
        pts[CLS_PLANE_V * CLS_W + k] = 0.0f;
    }
    if (one_triangle) { /* lane 0's gathered values to every lane */
        for (int a = 0; a < 9; ++a) {
            vstoreW((floatW)v[a][0], 0, v[a]);
            vstoreW((floatW)n[a][0], 0, n[a]);
        }
        vstoreW((floatW)has_normals[0], 0, has_normals);
        const int material_planes[] = {
            CLS_PLANE_KDR,   CLS_PLANE_KDG,   CLS_PLANE_KDB,   CLS_PLANE_KSR,
            CLS_PLANE_KSG,   CLS_PLANE_KSB,   CLS_PLANE_NS,    CLS_PLANE_BASER,
            CLS_PLANE_BASEG, CLS_PLANE_BASEB, CLS_PLANE_UNLIT, CLS_PLANE_KAR,
            CLS_PLANE_KAG,   CLS_PLANE_KAB,   CLS_PLANE_U,     CLS_PLANE_V};
        for (int p = 0; p < (int)(sizeof(material_planes) / sizeof(material_planes[0])); ++p) {
            float* plane = pts + material_planes[p] * CLS_W;
            vstoreW((floatW)plane[0], 0, plane);
        }
    }
#define LANES(a) convert_realW(vloadW(0, a))
    /* The camera ray through each pixel centre (SPEC §1). */
    real3 eye = real3_of(camera.eye, camera.eye_lo);
    real3 fwd = real3_of(camera.forward, camera.forward_lo);
    real3 right = real3_of(camera.right, camera.right_lo);
    real3 up = real3_of(camera.up, camera.up_lo);
    real tan_x = REAL(camera.right.w, camera.right_lo.w);
    real tan_y = REAL(camera.up.w, camera.up_lo.w);
    realW sx = (convert_realW(cxW) / (real)camera.eye.w * (real)2 - (real)1) * tan_x;
    realW sy = ((real)1 - convert_realW(cyW) / (real)camera.forward.w * (real)2) * tan_y;
    real3W dir = {fwd.x + sx * right.x + sy * up.x, fwd.y + sx * right.y + sy * up.y,
                  fwd.z + sx * right.z + sy * up.z};
    dir = normalize3R(dir);
    /* Möller–Trumbore: P = eye + t·dir = (1−b1−b2)·p0 + b1·p1 + b2·p2 */
    real3W p0 = {LANES(v[0]), LANES(v[1]), LANES(v[2])};
    real3W p1 = {LANES(v[3]), LANES(v[4]), LANES(v[5])};
    real3W p2 = {LANES(v[6]), LANES(v[7]), LANES(v[8])};
    real3W e1 = {p1.x - p0.x, p1.y - p0.y, p1.z - p0.z};
    real3W e2 = {p2.x - p0.x, p2.y - p0.y, p2.z - p0.z};
    real3W pvec = cross3R(dir, e2);
    realW det = dot3R(e1, pvec);
    real3W tvec = {eye.x - p0.x, eye.y - p0.y, eye.z - p0.z};
    real3W qvec = cross3R(tvec, e1);
    realW inv_det = (real)1 / det;
    realW b1 = dot3R(tvec, pvec) * inv_det;
    realW b2 = dot3R(dir, qvec) * inv_det;
    realW t = dot3R(e2, qvec) * inv_det;
    /* resolve_geometry's fallback: the centroid for a ray parallel to the plane (|cos| < 1e-6),
     * a hit behind the eye, a degenerate face. */
    real3W ng = cross3R(e1, e2);
    realW area2 = sqrt(dot3R(ng, ng));
    realW third = (realW)((real)1 / (real)3);
    real threshold = (real)1e-6;
    realW hit = fabs(det) > threshold * area2 && t > (real)0 && isfinite(b1) && isfinite(b2)
                    ? (realW)1
                    : (realW)0;
    b1 = hit != (real)0 ? b1 : third;
    b2 = hit != (real)0 ? b2 : third;
    realW b0 = (real)1 - b1 - b2;
    real3W P = {b0 * p0.x + b1 * p1.x + b2 * p2.x, b0 * p0.y + b1 * p1.y + b2 * p2.y,
                b0 * p0.z + b1 * p1.z + b2 * p2.z};
    realW smooth = LANES(has_normals);
    real3W N = {smooth != (real)0 ? b0 * LANES(n[0]) + b1 * LANES(n[3]) + b2 * LANES(n[6]) : ng.x,
                smooth != (real)0 ? b0 * LANES(n[1]) + b1 * LANES(n[4]) + b2 * LANES(n[7]) : ng.y,
                smooth != (real)0 ? b0 * LANES(n[2]) + b1 * LANES(n[5]) + b2 * LANES(n[8]) : ng.z};
    N = normalize3R(N);
    real3W V = {eye.x - P.x, eye.y - P.y, eye.z - P.z};
    V = normalize3R(V);
    realW facing = dot3R(N, V);
    N.x = facing < (real)0 ? -N.x : N.x; /* two-sided shading */
    N.y = facing < (real)0 ? -N.y : N.y;
    N.z = facing < (real)0 ? -N.z : N.z;
#undef LANES
    put_split_lanes(pts, CLS_PLANE_PX, CLS_PLANE_PX_LO, P.x);
    put_split_lanes(pts, CLS_PLANE_PY, CLS_PLANE_PY_LO, P.y);
    put_split_lanes(pts, CLS_PLANE_PZ, CLS_PLANE_PZ_LO, P.z);
    put_split_lanes(pts, CLS_PLANE_NX, CLS_PLANE_NX_LO, N.x);
    put_split_lanes(pts, CLS_PLANE_NY, CLS_PLANE_NY_LO, N.y);
    put_split_lanes(pts, CLS_PLANE_NZ, CLS_PLANE_NZ_LO, N.z);
    vstoreW(convert_floatW(V.x), 0, pts + CLS_PLANE_VX * CLS_W);
    vstoreW(convert_floatW(V.y), 0, pts + CLS_PLANE_VY * CLS_W);
    vstoreW(convert_floatW(V.z), 0, pts + CLS_PLANE_VZ * CLS_W);

    ShadowInputs sh = shadow_inputs(pts, shadow_maps, shadow_map_count, shadow_texels);
    ShadeState st;
    shade_lights(pts, g, CLS_LIGHT_TYPES(CLS_LIGHT_PASS) & sh, &st);
    floatW r, gr, b;
    shade_finish(pts, g, CLS_LIGHT_TYPES(CLS_LIGHT_PASS) & sh, &st, &r, &gr, &b);
    for (uint p = 0; p < stored_planes; ++p) /* uniform */
        vstoreW(vloadW(0, pts + p * CLS_W), g, aov + p * stride);
    vstoreW(r, g, out);
    vstoreW(gr, g, out + stride);
    vstoreW(b, g, out + 2 * stride);
}
#undef PLANE
