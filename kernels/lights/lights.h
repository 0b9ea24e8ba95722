/* clshade — the light types the shade kernel loops over: one X(name, Record) a type, in the order
 * the kernel visits them (the order of additions, so it is part of the bit-exact output).
 *
 * kernels/shade.cl generates its argument list (a buffer and a count a type) and its loops from
 * this list, and the host (host/gpu/lights.h) its PackedLights fields, its kernel arguments and
 * the program's file list ("lights/<name>.h"). Environment lights have no record of their own:
 * they pack into `directional` records.
 *
 * Device data layout, chosen for what comes next (docs/design.md, "Device data"): one array of
 * fixed-size records per type, read whole by every work-item (uniform across lanes, so the loop
 * over a type is branch-free SIMD). A per-cluster light list (SPEC §3.7) becomes, per cluster and
 * type, an (offset, count) into an index array of that type; a shadowed light's record carries
 * the index of its shadow map, whose lookup multiplies Incident.attenuation; an area light is a
 * new type with its own record and loop. */
#ifndef CLS_LIGHTS_H
#define CLS_LIGHTS_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#include "kernels/lights/area.h"
#include "kernels/lights/directional.h"
#include "kernels/lights/point.h"
#include "kernels/lights/spot.h"
#endif

/* Every type with a device record: the host's PackedLights, DeviceLights, kernel arguments and
 * file list come from this list. */
#define CLS_LIGHT_TYPES(X)       \
    CLS_DIRECTION_LIGHT_TYPES(X) \
    CLS_AREA_LIGHT_TYPES(X)

/* The types that light P from one direction vL (<type>_incident, <type>_colour,
 * <type>_lit_precise): kernels/shade.cl's CLS_LIGHT_LOOP. */
#define CLS_DIRECTION_LIGHT_TYPES(X) \
    X(point, ClsPointLight)          \
    X(spot, ClsSpotLight)            \
    X(directional, ClsDirectionalLight)

/* The types that light P from a solid angle (<type>_pixel once a pixel, <type>_terms a light:
 * the diffuse and specular integrals that multiply L_e): kernels/shade.cl's
 * CLS_AREA_LIGHT_LOOP. Their kernel files come after kernels/ltc_table.h. */
#define CLS_AREA_LIGHT_TYPES(X) X(area, ClsAreaLight)

#endif /* CLS_LIGHTS_H */
