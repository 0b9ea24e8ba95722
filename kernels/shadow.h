/* clshade — shadow-map lookup (SPEC §3.5): the visibility V ∈ [0, 1] of one shadowed light at
 * the lanes' surface points, multiplied into Incident.attenuation in the light loops
 * (kernels/shade.cl). The maps are rasterized by the host (host/raster/shadow_maps.cpp) and
 * packed by host/gpu/shadows.cpp; the lookup is documented step by step in docs/shadows.md,
 * and the reference (reference/shadows.cpp) implements the same steps on its own.
 *
 * With doubles (CLS_FP64) the lookup's geometry runs in double from the G-buffer's residual
 * planes: its depth compare and its texel choice (hard filter, cube face) are discontinuous, and
 * in double they fall where the double-precision reference puts them. The hard and 2 × 2 filters
 * then compare in float against zr rounded up to a float, which for a float depth decides
 * exactly as the double compare does, and weight their taps in float (the weights are
 * continuous). The texels are read from 4 × 4 tiles (CLS_SHADOW_TILE). */
#ifndef CLS_SHADOW_H
#define CLS_SHADOW_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#endif

/* One shadow map (a cube map's six faces in one record). */
typedef struct {
    CLS_FLOAT4 origin;  /* xyz: the light (perspective, cube) or the map plane's centre (ortho);
                           w: kind, 0 perspective, 1 orthographic, 2 cube */
    CLS_FLOAT4 right;   /* xyz: unit right axis; w: scale, texels per unit of tangent (perspective,
                           cube) or of length (orthographic) */
    CLS_FLOAT4 up;      /* xyz: unit up axis; w: resolution R (texels a side) */
    CLS_FLOAT4 forward; /* xyz: unit view axis; w: the PCF radius r in texels, 0 = hard */
    CLS_FLOAT4 bias;    /* x: constant bias, y: slope bias, z: normal offset (texels); w: 0 */
    CLS_UINT offset;    /* the first texel of face 0 in the texel array; faces follow, each in
                           tiles (shadow_texel_offset) */
    CLS_UINT pad[3];
} ClsShadowMap;

/* A face's texels on the device: R padded to Rp, a multiple of CLS_SHADOW_TILE, and stored in
 * CLS_SHADOW_TILE × CLS_SHADOW_TILE tiles of 16 floats (one 64-byte cache line), tiles row-major,
 * texels row-major within a tile (host/gpu/shadows.cpp writes them so): a 2 × 2 filter's taps
 * and a row of lanes' lookups touch fewer lines than in a row-major map. */
#define CLS_SHADOW_TILE 4

#define CLS_SHADOW_PERSPECTIVE 0.0f
#define CLS_SHADOW_ORTHOGRAPHIC 1.0f
#define CLS_SHADOW_CUBE 2.0f
/* tan θ of the slope bias is clamped here (N·vL ≥ 0.05, θ ≤ 87°). */
#define CLS_SHADOW_MIN_COS 0.05

#ifdef __OPENCL_C_VERSION__
#ifdef CLS_FP64
typedef doubleW shrealW;
#define convert_shrealW(x) convert_doubleW(x)
#else
typedef floatW shrealW;
#define convert_shrealW(x) (x)
#endif
typedef struct {
    shrealW x, y, z;
} shreal3W;

/* What every lookup of a work-item shares: the maps, their texels, P and N at the lanes. */
typedef struct {
    __global const ClsShadowMap* maps;
    __global const float* texels;
    shreal3W P, N;
} ShadowInputs;

/* texels[index] per lane. */
inline floatW gather_texels(__global const float* texels, intW index) {
#if CLS_W == 1
    return texels[index];
#else
    int i[CLS_W];
    float v[CLS_W];
    CLS_CAT(vstore, CLS_W)(index, 0, i);
    for (int k = 0; k < CLS_W; ++k) v[k] = texels[i[k]];
    return vloadW(0, v);
#endif
}

/* Texel (i, j)'s offset in its face as x_part(i) + y_part(j) (see CLS_SHADOW_TILE): x_part(i) =
 * 16·⌊i/4⌋ + i mod 4, y_part(j) = 4·Rp·⌊j/4⌋ + 4·(j mod 4). */
inline intW shadow_x_part(intW i) { return ((i >> 2) << 4) + (i & 3); }
inline intW shadow_y_part(intW j, int Rp) { return (j >> 2) * (Rp << 2) + ((j & 3) << 2); }

/* The tent's weight of the tap whose centre is at c: max(0, r − |u − c|)/r² (a sum of 1 over the
 * 2r taps of an axis; used for r ≥ 2, the hard and r = 1 filters have their own code). */
inline shrealW tent_weight(shrealW u, shrealW c, float r) {
    return fmax((shrealW)0.0f, (shrealW)r - fabs(u - c)) * (1.0f / (r * r));
}

/* V of map `slot` − 1 at the lanes, vL the unit direction toward the light (docs/shadows.md). */
inline floatW shadow_visibility(const ShadowInputs* in, float slot, float3W vL) {
    ClsShadowMap m = in->maps[(int)slot - 1];
    const float kind = m.origin.w, scale = m.right.w, R = m.up.w, r = m.forward.w;
    shreal3W d = {in->P.x - m.origin.x, in->P.y - m.origin.y, in->P.z - m.origin.z};
    /* 1. The texel's size at P: z/scale (perspective, cube: z the depth along the view axis, a
     *    cube's the largest |component|), 1/scale (orthographic). */
    shrealW z0 = d.x * m.forward.x + d.y * m.forward.y + d.z * m.forward.z;
    if (kind == CLS_SHADOW_CUBE) z0 = fmax(fabs(d.x), fmax(fabs(d.y), fabs(d.z)));
    shrealW t = kind == CLS_SHADOW_ORTHOGRAPHIC ? (shrealW)(1.0f / scale) : z0 * (1.0f / scale);
    /* 2. The slope bias's tan θ, cos θ = N·vL clamped to [0.05, 1]. */
    shrealW c = clamp(in->N.x * convert_shrealW(vL.x) + in->N.y * convert_shrealW(vL.y) +
                          in->N.z * convert_shrealW(vL.z),
                      (shrealW)CLS_SHADOW_MIN_COS, (shrealW)1.0f);
    shrealW sin_theta = sqrt(fmax((shrealW)0.0f, 1.0f - c * c));
    shrealW tan_theta = sin_theta / c;
    /* 3. The lookup point moves along N by normal_offset · sin θ texels. */
    shrealW off = t * m.bias.z * sin_theta;
    d.x += in->N.x * off;
    d.y += in->N.y * off;
    d.z += in->N.z * off;
    /* 4. Its map coordinates: depth zp, texel position (u, v), face. */
    shrealW zp, a, b;
    intW face = (intW)0;
    if (kind == CLS_SHADOW_CUBE) {
        /* The face of the largest |component| (X on ties with Y or Z, Y on ties with Z), +X −X
         * +Y −Y +Z −Z; its axes (loaders/shadow.cpp, cube_face_axes): ±X: right (0,0,±1), up
         * (0,1,0); ±Y: right (±1,0,0), up (0,0,1); ±Z: right (∓1,0,0), up (0,1,0). */
        shrealW ax = fabs(d.x), ay = fabs(d.y), az = fabs(d.z);
        shrealW sx = d.x >= 0.0f ? (shrealW)1.0f : (shrealW)-1.0f;
        shrealW sy = d.y >= 0.0f ? (shrealW)1.0f : (shrealW)-1.0f;
        shrealW sz = d.z >= 0.0f ? (shrealW)1.0f : (shrealW)-1.0f;
#define CLS_X_MAJOR (ax >= ay && ax >= az)
#define CLS_Y_MAJOR (ay >= az)
        zp = CLS_X_MAJOR ? ax : CLS_Y_MAJOR ? ay : az;
        a = CLS_X_MAJOR ? sx * d.z : CLS_Y_MAJOR ? sy * d.x : -sz * d.x;
        b = CLS_X_MAJOR ? d.y : CLS_Y_MAJOR ? d.z : d.y;
        shrealW f = CLS_X_MAJOR   ? 0.5f - 0.5f * sx
                    : CLS_Y_MAJOR ? 2.5f - 0.5f * sy
                                  : 4.5f - 0.5f * sz;
#undef CLS_X_MAJOR
#undef CLS_Y_MAJOR
        face = convert_intW(f);
    } else {
        zp = d.x * m.forward.x + d.y * m.forward.y + d.z * m.forward.z;
        a = d.x * m.right.x + d.y * m.right.y + d.z * m.right.z;
        b = d.x * m.up.x + d.y * m.up.y + d.z * m.up.z;
    }
    shrealW u, v;
    if (kind == CLS_SHADOW_ORTHOGRAPHIC) {
        u = a * scale + 0.5f * R;
        v = 0.5f * R - b * scale;
    } else {
        shrealW inv_z = 1.0f / fmax(zp, (shrealW)1e-30f);
        u = a * inv_z * scale + 0.5f * R;
        v = 0.5f * R - b * inv_z * scale;
    }
    /* Far outside the map every tap is an edge texel anyway: (u, v) are clamped to
     * [−(r+2), R+r+2], which keeps the texel indices in int range. */
    u = clamp(u, (shrealW)(-(r + 2.0f)), (shrealW)(R + r + 2.0f));
    v = clamp(v, (shrealW)(-(r + 2.0f)), (shrealW)(R + r + 2.0f));
    /* 5. The biased receiver depth. */
    shrealW zr = zp - t * (m.bias.x + m.bias.y * tan_theta);
    /* 6. The filter: taps (i, j) with weights w(i)·w(j); a tap is lit where zr ≤ depth. */
    const int Ri = (int)R, Rp = (Ri + CLS_SHADOW_TILE - 1) & -CLS_SHADOW_TILE;
    intW base = (intW)(int)m.offset + face * (Rp * Rp);
    floatW Vf;
    if (r <= 1.0f) {
        /* Hard and the 2 × 2 (bilinear) tent, straight-line: the compares in float against zr
         * rounded up to a float (for a float depth, zr ≤ depth ⇔ ⌈zr⌉ ≤ depth: the same
         * decisions as in double), the weights in float (continuous in u, v: float rounding
         * moves V by ~1e-7). */
        floatW zf = convert_floatW(zr);
        zf = select(zf, nextafter(zf, (floatW)INFINITY), convert_intW(convert_shrealW(zf) < zr));
        if (r == 0.0f) {
            intW i = clamp(convert_intW(floor(u)), 0, Ri - 1);
            intW j = clamp(convert_intW(floor(v)), 0, Ri - 1);
            intW at = base + shadow_y_part(j, Rp) + shadow_x_part(i);
            Vf = select((floatW)0.0f, (floatW)1.0f, zf <= gather_texels(in->texels, at));
        } else {
            shrealW iu0 = floor(u - 0.5f), jv0 = floor(v - 0.5f);
            /* w(u, i₀ + ½) = 1 − fu, w(u, i₀ + 1½) = fu */
            floatW fu = convert_floatW(u - 0.5f - iu0), fv = convert_floatW(v - 0.5f - jv0);
            intW i0 = convert_intW(iu0), j0 = convert_intW(jv0);
            intW ia = shadow_x_part(clamp(i0, 0, Ri - 1));
            intW ib = shadow_x_part(clamp(i0 + 1, 0, Ri - 1));
            intW ra = base + shadow_y_part(clamp(j0, 0, Ri - 1), Rp);
            intW rb = base + shadow_y_part(clamp(j0 + 1, 0, Ri - 1), Rp);
            floatW l00 =
                select((floatW)0.0f, (floatW)1.0f, zf <= gather_texels(in->texels, ra + ia));
            floatW l10 =
                select((floatW)0.0f, (floatW)1.0f, zf <= gather_texels(in->texels, ra + ib));
            floatW l01 =
                select((floatW)0.0f, (floatW)1.0f, zf <= gather_texels(in->texels, rb + ia));
            floatW l11 =
                select((floatW)0.0f, (floatW)1.0f, zf <= gather_texels(in->texels, rb + ib));
            Vf = (1.0f - fv) * ((1.0f - fu) * l00 + fu * l10) + fv * ((1.0f - fu) * l01 + fu * l11);
        }
    } else {
        const int taps = 2 * (int)r;
        shrealW iu0 = floor(u - 0.5f) - (r - 1.0f);
        shrealW jv0 = floor(v - 0.5f) - (r - 1.0f);
        intW i0 = convert_intW(iu0), j0 = convert_intW(jv0);
        shrealW V = (shrealW)0.0f;
        for (int jb = 0; jb < taps; ++jb) {
            intW row_at = base + shadow_y_part(clamp(j0 + jb, 0, Ri - 1), Rp);
            shrealW wy = tent_weight(v, jv0 + (jb + 0.5f), r);
            shrealW row = (shrealW)0.0f;
            for (int ia = 0; ia < taps; ++ia) {
                intW at = row_at + shadow_x_part(clamp(i0 + ia, 0, Ri - 1));
                shrealW wx = tent_weight(u, iu0 + (ia + 0.5f), r);
                shrealW depth = convert_shrealW(gather_texels(in->texels, at));
                row += zr <= depth ? wx : (shrealW)0.0f;
            }
            V += wy * row;
        }
#ifdef CLS_FP64
        Vf = convert_floatW(V);
#else
        Vf = V;
#endif
    }
    /* Behind a perspective or cube map's eye (zp ≤ 0): lit. */
    if (kind != CLS_SHADOW_ORTHOGRAPHIC) Vf = select((floatW)1.0f, Vf, convert_intW(zp > 0.0f));
    return Vf;
}
#endif

#endif /* CLS_SHADOW_H */
