/* clshade — lane width of the shading kernels.
 *
 * Each shade work-item handles CLS_W shading points held in explicit vectors (structure of
 * arrays): on PoCL's CPU device a kernel whose body holds a loop is not vectorised across
 * work-items, so the kernels vectorise themselves. The host picks CLS_W per device (16 on a CPU,
 * 1 on a GPU, where the hardware vectorises across work-items) and passes -DCLS_W=...; the same
 * source serves both.
 */
#ifndef CLS_W
#define CLS_W 16
#endif

#define CLS_CAT_(a, b) a##b
#define CLS_CAT(a, b) CLS_CAT_(a, b)

#if CLS_W == 1
typedef float floatW;
typedef int intW;
#define vloadW(i, p) ((p)[i])
#define vstoreW(v, i, p) ((p)[i] = (v))
#define as_intW(x) as_int(x)
#define as_floatW(x) as_float(x)
#define convert_intW(x) convert_int(x)
#define convert_floatW(x) convert_float(x)
#elif CLS_W == 4 || CLS_W == 8 || CLS_W == 16
typedef CLS_CAT(float, CLS_W) floatW;
typedef CLS_CAT(int, CLS_W) intW;
#define vloadW(i, p) CLS_CAT(vload, CLS_W)(i, p)
#define vstoreW(v, i, p) CLS_CAT(vstore, CLS_W)(v, i, p)
#define as_intW(x) CLS_CAT(as_int, CLS_W)(x)
#define as_floatW(x) CLS_CAT(as_float, CLS_W)(x)
#define convert_intW(x) CLS_CAT(convert_int, CLS_W)(x)
#define convert_floatW(x) CLS_CAT(convert_float, CLS_W)(x)
#else
#error "CLS_W must be 1, 4, 8 or 16"
#endif

/* anyW(c): some lane of the comparison result c is true. (OpenCL's any() of a scalar tests its
 * sign bit, and a scalar comparison gives 1, not −1.) */
#if CLS_W == 1
#define anyW(c) (c)
#else
#define anyW(c) any(c)
#endif

/* Doubles, where the device has them (the host passes -DCLS_FP64): used only for decisions that
 * the SPEC's model makes discontinuous (the two-sided flip, S = 0 at N·vL ≤ 0), so that the
 * kernels decide them as the double-precision reference does. */
#ifdef CLS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#if CLS_W == 1
typedef double doubleW;
#define convert_doubleW(x) convert_double(x)
#define positiveW(x) ((x) > 0.0)
#else
typedef CLS_CAT(double, CLS_W) doubleW;
#define convert_doubleW(x) CLS_CAT(convert_double, CLS_W)(x)
#define positiveW(x) convert_intW((x) > 0.0) /* −1 / 0 per lane */
#endif
#endif

/* Three lanes-wide floats: a W-wide bundle of 3-vectors, in SoA form. */
typedef struct {
    floatW x, y, z;
} float3W;

inline floatW dot3W(float3W a, float3W b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/* 1/√x for x > 0, to within a few float ulps. PoCL 3.1 lowers rsqrt() on floatW to vsqrtps +
 * vdivps, two trips through the divider per call, which bounds the light loop. Where the device
 * has a hardware estimate y (AVX-512's 14-bit vrsqrt14ps; AVX's 12-bit vrsqrtps on each 8-lane
 * half) it is refined by one third-order step y·(1 + r/2 + 3r²/8), r = 1 − x·y² (a relative
 * error e becomes ≈ 5e³/16: below float rounding from either estimate), five pipelined FP ops.
 * One Newton step y·(1.5 − ½·x·y²) would leave AVX's estimate 1.5·e² ≈ 2e-7 off, and (N·H)^Ns
 * multiplies that by Ns (KernelSpecular.HighExponentStaysAccurate). Elsewhere (other lane
 * counts, GPUs): rsqrt(). */
inline floatW rsqrtW(floatW x) {
#if defined(__AVX512F__) && CLS_W == 16
    const floatW y = __builtin_ia32_rsqrt14ps512_mask(x, (floatW)0.0f, (ushort)0xffff);
#elif defined(__AVX__) && CLS_W == 16
    floatW y;
    y.lo = __builtin_ia32_rsqrtps256(x.lo);
    y.hi = __builtin_ia32_rsqrtps256(x.hi);
#elif defined(__AVX__) && CLS_W == 8
    const floatW y = __builtin_ia32_rsqrtps256(x);
#else
#define CLS_RSQRT_PORTABLE
    return rsqrt(x);
#endif
#ifndef CLS_RSQRT_PORTABLE
    const floatW r = fma(-x * y, y, (floatW)1.0f);
    return fma(y * r, fma((floatW)0.375f, r, (floatW)0.5f), y);
#endif
}
