/* clshade — data that crosses the host/kernel boundary, declared once for both sides.
 *
 * This file is compiled as C++ by the host (host/gpu_types.h includes it) and as OpenCL C by
 * every program (it is the first source of each). Every field is a 4-float vector so the layout
 * is identical under both compilers: 16-byte aligned, no implicit padding; the host
 * static_asserts each size. Positions in the comments: .x .y .z .w of each float4.
 */
#ifndef CLSHADE_TYPES_H
#define CLSHADE_TYPES_H

#ifdef __OPENCL_C_VERSION__
#define CLS_FLOAT4 float4
#define CLS_UINT uint
#else
#include <CL/cl_platform.h>
#define CLS_FLOAT4 cl_float4
#define CLS_UINT cl_uint
#endif

/* The light records are declared with their types, in kernels/lights/<type>.h. */

/* A material, as the resolve kernel needs it (SPEC §3.1, §3.2). */
typedef struct {
    CLS_FLOAT4 Ka; /* xyz: Ka; w: Ns */
    CLS_FLOAT4 Kd; /* xyz: Kd; w: illum as a float: 0, 1 or 2 (the host maps others to 2) */
    CLS_FLOAT4 Ks; /* xyz: Ks; w: unused (0) */
    CLS_FLOAT4 Ke; /* xyz: Ke; w: unused (0) */
} ClsMaterial;

/* The SPEC §1 pinhole camera: the ray of pixel (x, y) has direction
 * normalize(forward + ((x+0.5)/W·2−1)·tan_half_x·right + (1−(y+0.5)/H·2)·tan_half_y·up). */
typedef struct {
    CLS_FLOAT4 eye;     /* xyz: eye position; w: image width (as float) */
    CLS_FLOAT4 forward; /* xyz: unit view direction; w: image height (as float) */
    CLS_FLOAT4 right;   /* xyz: unit right; w: tan(fov_x / 2) */
    CLS_FLOAT4 up;      /* xyz: unit up; w: tan(fov_y / 2) */
    /* The double-precision residuals (value − its float) of the four above, xyz and w: with
     * them a device with doubles rebuilds the host's double camera frame to ~1e-14. */
    CLS_FLOAT4 eye_lo, forward_lo, right_lo, up_lo;
} ClsCamera;

/* The shading inputs of one scene, uniform over every pixel. */
typedef struct {
    CLS_FLOAT4 ambient; /* xyz: Ia; w: unused (0) */
} ClsSceneConstants;

/* A triangle as the resolve kernels read it: CLS_TRI_UINTS uints a triangle, in Scene order.
 * Vertex k's position index at CLS_TRI_V0 + k, its normal index at CLS_TRI_N0 + k (all three
 * CLS_TRI_NO_NORMAL for a face without `vn`: it shades with its geometric normal), then the
 * material index, then vertex k's texture coordinate index at CLS_TRI_T0 + k (all three
 * CLS_TRI_NO_TEXCOORD for a face without `vt`). Packed by host/gpu/device_scene.cpp. */
#define CLS_TRI_V0 0
#define CLS_TRI_N0 3
#define CLS_TRI_MATERIAL 6
#define CLS_TRI_T0 7
#define CLS_TRI_UINTS 10
#define CLS_TRI_NO_NORMAL 0xFFFFFFFFu
#define CLS_TRI_NO_TEXCOORD 0xFFFFFFFFu

/* Texture maps (SPEC §3.6, docs/textures.md). A material's maps: CLS_MAP_SLOTS records of
 * CLS_MAP_FLOATS floats each, material m's slot k at maps[(m·CLS_MAP_SLOTS + k)·CLS_MAP_FLOATS]:
 * the texture index (−1: no map), the -s scale and -o offset of (u, v), -clamp (1 on, 0 repeat)
 * and -bm. A texture is CLS_TEX_UINTS uints (its first level record, its level count); a level
 * CLS_LEVEL_UINTS uints (its first texel in the float4 texel array, width, height); texels are
 * RGBA float4s, row 0 at the top of the image. */
#define CLS_MAP_KA 0
#define CLS_MAP_KD 1
#define CLS_MAP_KS 2
#define CLS_MAP_NS 3
#define CLS_MAP_D 4
#define CLS_MAP_BUMP 5
#define CLS_MAP_NORM 6
#define CLS_MAP_SLOTS 7
#define CLS_MAP_TEXTURE 0
#define CLS_MAP_SU 1
#define CLS_MAP_SV 2
#define CLS_MAP_OU 3
#define CLS_MAP_OV 4
#define CLS_MAP_CLAMP 5
#define CLS_MAP_BM 6
#define CLS_MAP_FLOATS 8
#define CLS_TEX_FIRST_LEVEL 0
#define CLS_TEX_LEVELS 1
#define CLS_TEX_UINTS 2
#define CLS_LEVEL_OFFSET 0
#define CLS_LEVEL_WIDTH 1
#define CLS_LEVEL_HEIGHT 2
#define CLS_LEVEL_UINTS 4
#define CLS_FILTER_TRILINEAR 0u
#define CLS_FILTER_ANISOTROPIC 1u
#define CLS_ANISO_MAX_PROBES 16

/* G-buffer planes: the resolve kernel writes one float per shading point per plane, plane p of
 * point i at gbuf[p * stride + i]. The shade kernel reads them W lanes at a time. */
#define CLS_PLANE_PX 0
#define CLS_PLANE_PY 1
#define CLS_PLANE_PZ 2
#define CLS_PLANE_NX 3
#define CLS_PLANE_NY 4
#define CLS_PLANE_NZ 5
#define CLS_PLANE_VX 6
#define CLS_PLANE_VY 7
#define CLS_PLANE_VZ 8
#define CLS_PLANE_KDR 9
#define CLS_PLANE_KDG 10
#define CLS_PLANE_KDB 11
#define CLS_PLANE_KSR 12 /* Ks as used: 0 for illum 1 */
#define CLS_PLANE_KSG 13
#define CLS_PLANE_KSB 14
#define CLS_PLANE_NS 15
#define CLS_PLANE_BASER 16 /* Ka∘Ia + Ke: the light-independent part of L */
#define CLS_PLANE_BASEG 17
#define CLS_PLANE_BASEB 18
#define CLS_PLANE_UNLIT 19 /* 1 for illum 0 (L = Kd), else 0 */
#define CLS_PLANE_KAR 20   /* Ka, for the AOVs */
#define CLS_PLANE_KAG 21
#define CLS_PLANE_KAB 22
#define CLS_PLANE_U 23 /* the texture coordinates used (SPEC §3.6), 0 for a face without `vt` */
#define CLS_PLANE_V 24
#define CLS_PLANE_AOV_COUNT 25 /* the AOVs' planes: the first ones, PX … V */
/* The double-precision residuals of P and N (value − its float), written where the device has
 * doubles, else 0. The shade kernel reads them only to decide the sign of N·vL in the rare lanes
 * where the float product is within rounding of 0 (kernels/shade.cl, lit_toward_*). */
#define CLS_PLANE_PX_LO 25
#define CLS_PLANE_PY_LO 26
#define CLS_PLANE_PZ_LO 27
#define CLS_PLANE_NX_LO 28
#define CLS_PLANE_NY_LO 29
#define CLS_PLANE_NZ_LO 30
#define CLS_PLANE_COUNT 31

#endif /* CLSHADE_TYPES_H */
