/* clshade — the terms of the Blinn-Phong and Phong models (SPEC §3.2), one function a term.
 * Each takes W lanes of shading points; light data is uniform across lanes. */

/* x^n for x in [0, 1] and n ≥ 0, as exp2(n·log2(x)) with polynomial log2 and exp2.
 * Why not pow(): PoCL 3.1's pow/powr/native_powr are the full-precision library calls, which
 * dominate the light loop; validation needs rel ≤ 1e-3 and this needs about 20 FP ops.
 * Accuracy (checked against x^n in double over x in (0, 1], n in [1, 1000], wherever x^n ≥ 1e-5):
 * relative error ≤ 4e-5, most of it the float rounding of x itself amplified by n (n·2^-24·ln2).
 *   log2: x = 2^e·m with m in [√½, √2) taken from the float's bits; log2(m) = 2/ln2·atanh(t),
 *     t = (m−1)/(m+1), |t| ≤ 0.1716, odd series to t^5 (next term 0.32·t^7 ≤ 1.4e-6 absolute,
 *     relative to log2(m) at most 5e-6; at m = 1, where Ns = 1000 lives, it vanishes as t^6).
 *   exp2: y = k + f, k = round(y), |f| ≤ ½: 2^f by a degree-4 polynomial with p(0) = 1 fitted
 *     for the least maximum relative error (scripts/fit_exp2.py: 2.9e-6 as float evaluates it;
 *     the degree-5 Taylor series of e^(f·ln2) it replaced had 2.5e-6 for two more operations).
 * x ≤ 0 gives 0 for every n, n = 0 included: S is 0 wherever its base max(0, ·) is 0; so does a
 * result below 2^-64 (see below). */
inline floatW spec_pow(floatW x0, floatW n) {
    floatW x = fmax(x0, (floatW)1e-30f); /* keeps log2 finite; x0 ≤ 0 is masked below */
    /* subtracting the bits of √½ puts m in [√½, √2) directly: e = exponent of x/√½ */
    intW bits = as_intW(x);
    intW e = (bits - 0x3f3504f3) >> 23;
    floatW m = as_floatW(bits - (e << 23));
    floatW t = (m - 1.0f) / (m + 1.0f);
    floatW t2 = t * t;
    floatW log2m = t * (2.8853900818f +             /* 2/ln2      */
                        t2 * (0.9617966939f +       /* 2/(3 ln2)  */
                              t2 * 0.5770780164f)); /* 2/(5 ln2)  */
    floatW y = n * (convert_floatW(e) + log2m);
    /* Below 2^-64 the result is 0: S then scales E·Ks (≥ 2^-64 · the pixel's own light) by less
     * than float rounding of anything it is added to, and keeping it out of [2^-126, 2^-64) keeps
     * every product with it (attenuation, colour, Ks) out of the subnormal range, where Intel
     * cores take a microcode assist per operation (docs/performance.md, "Subnormals"). */
    intW negligible = y < -64.0f;
    y = fmax(y, (floatW)-64.0f);
    /* k = round-to-nearest(y) by adding 1.5·2^23: the sum's low mantissa bits then hold k
     * (PoCL 3.1's rint() on floatW is a ~15-instruction software sequence, not vrndscaleps) */
    floatW shifted = y + 12582912.0f;
    floatW f = y - (shifted - 12582912.0f);
    floatW p =
        1.0f + f * (0.693124193f + f * (0.240240986f + f * (0.0559064301f + f * 0.00958285318f)));
    /* 2^k: k + 127 in the exponent field; as_int(shifted) = 0x4b400000 + k */
    floatW two_k = as_floatW((as_intW(shifted) - (0x4b400000 - 127)) << 23);
    return select(p * two_k, (floatW)0.0f, (x0 <= 0.0f) | negligible);
}

/* Lambert's cosine: max(0, N·vL). */
inline floatW diffuse_term(floatW NoL) { return fmax(NoL, 0.0f); }

/* Both specular terms take the dot products the caller has anyway (N·V is per pixel, outside
 * the light loop) plus V and vL, and `lit`: the lanes where N·vL > 0 (decided by the caller,
 * kernels/shade.cl, lit_toward_*). */

/* Blinn-Phong: S = max(0, N·vH)^Ns, vH = normalize(vL + V); S = 0 where N·vL ≤ 0.
 * N·(vL + V) = N·vL + N·V saves a dot product. |vL + V|² is summed from the vector itself, not
 * as 2 + 2·V·vL: near the highlight, where Ns = 1000 amplifies every error of N·vH a
 * thousandfold, the ratio of two separately rounded scalars lost validation on the benchmark's
 * spot case (rel 1.3e-3) while the vector form keeps N·vH's error second order. */
inline floatW blinn_phong_specular(float3W V, float3W vL, floatW NoL, intW lit, floatW NoV,
                                   floatW VoL, floatW Ns) {
    float3W H = {vL.x + V.x, vL.y + V.y, vL.z + V.z};
    floatW NoH = (NoL + NoV) * rsqrtW(fmax(dot3W(H, H), 1e-30f));
    return select((floatW)0.0f, spec_pow(NoH, Ns), lit);
}

/* Phong: S = max(0, vR·V)^Ns, vR = 2(N·vL)N − vL, so vR·V = 2(N·vL)(N·V) − V·vL;
 * S = 0 where N·vL ≤ 0. */
inline floatW phong_specular(float3W V, float3W vL, floatW NoL, intW lit, floatW NoV, floatW VoL,
                             floatW Ns) {
    floatW RoV = 2.0f * NoL * NoV - VoL;
    return select((floatW)0.0f, spec_pow(RoV, Ns), lit);
}

#ifdef CLS_SPECULAR_PHONG
#define specular_term phong_specular
#else
#define specular_term blinn_phong_specular
#endif
