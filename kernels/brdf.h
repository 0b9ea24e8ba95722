/* clshade — the terms of the Blinn-Phong and Phong models (SPEC §3.2), one function a term.
 * Each takes W lanes of shading points; light data is uniform across lanes. */

/* x^n for x in [0, 1] and n ≥ 0, as exp2(n·log2(x)) with polynomial log2 and exp2.
 * Why not pow(): PoCL 3.1's pow/powr/native_powr are the full-precision library calls, which
 * dominate the light loop. Accuracy: |log2 error| < 2e-8 (series to t^9 on [√½, √2), next term
 * 0.26·t^11 ≤ 1e-9, plus float rounding), so at n = 1000 the result's relative error stays
 * below ~2e-5, well inside validation's 1e-3; exp2's polynomial is good to ~2e-7 relative.
 * x ≤ 0 gives 0 for every n, n = 0 included: S is 0 wherever its base max(0, ·) is 0. */
inline floatW spec_pow(floatW x0, floatW n) {
    floatW x = fmax(x0, (floatW)1e-30f); /* keeps log2 finite; x0 ≤ 0 is masked below */
    /* log2(x) = e + log2(m), m in [√½, √2) */
    intW bits = as_intW(x);
    intW e = ((bits >> 23) & 0xff) - 127;
    floatW m = as_floatW((bits & 0x007fffff) | 0x3f800000); /* mantissa in [1, 2) */
    intW big = m > 1.41421356f;
    m = select(m, m * 0.5f, big);
    e = select(e, e + 1, big);
    /* log2(m) = 2/ln2 · atanh(t), t = (m−1)/(m+1), |t| ≤ 0.1716: odd series to t^9 */
    floatW t = (m - 1.0f) / (m + 1.0f);
    floatW t2 = t * t;
    floatW log2m =
        t * (2.8853900818f +                 /* 2/ln2      */
             t2 * (0.9617966939f +           /* 2/(3 ln2)  */
                   t2 * (0.5770780164f +     /* 2/(5 ln2)  */
                         t2 * (0.4121985831f + /* 2/(7 ln2)  */
                               t2 * 0.3205988980f)))); /* 2/(9 ln2) */
    floatW y = n * (convert_floatW(e) + log2m);
    /* exp2(y) = 2^k · 2^f, k = round(y), f in [−½, ½]: Taylor series of e^(f·ln2) to f^6 */
    y = fmax(y, (floatW)-126.0f); /* below 2^-126 the result is 0 to float precision anyway */
    floatW k = rint(y);
    floatW f = (y - k) * 0.6931471806f; /* f·ln2 */
    floatW p = 1.0f + f * (1.0f + f * (0.5f + f * (0.1666666667f +
                         f * (0.0416666667f + f * (0.0083333333f + f * 0.0013888889f)))));
    return select(p * as_floatW((convert_intW(k) + 127) << 23), (floatW)0.0f, x0 <= 0.0f);
}

/* Lambert's cosine: max(0, N·vL). */
inline floatW diffuse_term(floatW NoL) { return fmax(NoL, 0.0f); }

/* Blinn-Phong: S = max(0, N·vH)^Ns, vH = normalize(vL + V); S = 0 where N·vL ≤ 0. */
inline floatW blinn_phong_specular(float3W N, float3W V, float3W vL, floatW NoL, floatW Ns) {
    float3W H = {vL.x + V.x, vL.y + V.y, vL.z + V.z};
    floatW NoH = dot3W(N, H) * rsqrt(fmax(dot3W(H, H), 1e-30f));
    return select((floatW)0.0f, spec_pow(fmax(NoH, 0.0f), Ns), NoL > 0.0f);
}

/* Phong: S = max(0, vR·V)^Ns, vR = 2(N·vL)N − vL; S = 0 where N·vL ≤ 0. */
inline floatW phong_specular(float3W N, float3W V, float3W vL, floatW NoL, floatW Ns) {
    floatW twoNoL = 2.0f * NoL;
    float3W R = {twoNoL * N.x - vL.x, twoNoL * N.y - vL.y, twoNoL * N.z - vL.z};
    floatW RoV = dot3W(R, V);
    return select((floatW)0.0f, spec_pow(fmax(RoV, 0.0f), Ns), NoL > 0.0f);
}

#ifdef CLS_SPECULAR_PHONG
#define specular_term phong_specular
#else
#define specular_term blinn_phong_specular
#endif
