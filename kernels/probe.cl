/* clshade — a diagnostic kernel, part of every frame program: what the device does with
 * subnormal floats under the program's build options. The host builds the frame program with
 * -cl-denorms-are-zero, and KernelDenormals.* (tests/) check through this kernel that the flag
 * reaches the hardware: on PoCL's CPU device, FTZ and DAZ in the worker threads' MXCSR.
 * in: {a, b, d, one} with a·b below FLT_MIN and d subnormal; out: {a·b, d·one}. */
__kernel void denormal_probe(__global const float* in, __global float* out) {
    if (get_global_id(0) != 0) return;
    out[0] = in[0] * in[1]; /* a subnormal result: 0 when results are flushed (FTZ) */
    out[1] = in[2] * in[3]; /* a subnormal operand: 0 when operands are flushed (DAZ) */
}
