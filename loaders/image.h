// clshade — a shaded frame as the kernels (and, converted, the reference) produce it and the image
// writers, the validator and the batch runner read it. No OpenCL here: whoever writes or compares
// images does not need the device headers.
#pragma once

#include <cstdint>
#include <vector>

namespace clshade {

struct ShadedImage {
    int width = 0, height = 0;
    std::vector<float> rgb;               // width·height·3, linear; background where uncovered
    std::vector<unsigned char> covered;   // 1 where a triangle covers the pixel centre
    // AOVs (SPEC §4), filled only when asked: per pixel, 3 floats (P, N, Ka, Kd, Ks) or 1 (Ns).
    std::vector<float> P, N, Ka, Kd, Ks, Ns;
    std::vector<std::int32_t> primid;
    double shade_ms = 0;  // device time of resolve + shade, with transfers
};

}  // namespace clshade
