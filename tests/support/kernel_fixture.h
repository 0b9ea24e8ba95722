// clshade tests — shading hand-made G-buffer points with the OpenCL kernels.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "host/gpu/shader.h"

namespace clshade::testing {

// One shading point as the resolve kernel would write it.
struct GPoint {
    glm::vec3 P{0.0f}, N{0, 1, 0}, V{0, 1, 0};
    glm::vec3 Kd{0.0f}, Ks{0.0f};
    float Ns = 1.0f;
    glm::vec3 base{0.0f};              // Ka∘Ia + Ke
    bool unlit = false;                // illum 0
    glm::vec3 P_lo{0.0f}, N_lo{0.0f};  // double-precision residuals (CLS_PLANE_*_LO)
};

// The process-wide runtime on the default (PoCL CPU) device, created once.
ClRuntime& test_runtime();
KernelShader& test_shader();

// Shades the points with the scene's lights and specular model on the device; returns L per point.
std::vector<glm::vec3> shade_points(const std::vector<GPoint>& points, const Scene& lights_from);
// The same with a shader of any layout (lanes, work-group size, doubles on or off).
std::vector<glm::vec3> shade_points(KernelShader& shader, const std::vector<GPoint>& points,
                                    const Scene& lights_from);

}  // namespace clshade::testing
