// Subnormal floats (issue 9): Intel cores take a microcode assist for every subnormal operand or
// result, so a kernel that makes them runs several times slower there, while AMD cores hide it
// and timing cannot show it. These tests check by construction instead of by timing: the frame
// program's -cl-denorms-are-zero reaches the hardware (FTZ and DAZ in PoCL's worker threads'
// MXCSR), and spec_pow's results stay out of the subnormal range without it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/gpu/shader.h"
#include "tests/support/kernel_fixture.h"

namespace clshade {
namespace {

struct Probe {
    float product, operand;
};

Probe probe(cl::Program& program) {
    ClRuntime& rt = testing::test_runtime();
    const float tiny = std::numeric_limits<float>::min();  // 2^-126, normal
    const float in[4] = {tiny, 0.25f, tiny * 0.5f /* subnormal */, 1.0f};
    EXPECT_EQ(std::fpclassify(in[2]), FP_SUBNORMAL);
    cl::Buffer b_in(rt.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof in,
                    const_cast<float*>(in));
    cl::Buffer b_out(rt.context(), CL_MEM_WRITE_ONLY, 2 * sizeof(float));
    cl::Kernel k(program, "denormal_probe");
    k.setArg(0, b_in);
    k.setArg(1, b_out);
    // Many work-groups, so that every worker thread of the device runs the probe's program at
    // least once before the one work-item that writes.
    rt.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(4096), cl::NDRange(1));
    float out[2] = {-1, -1};
    rt.queue().enqueueReadBuffer(b_out, CL_TRUE, 0, sizeof out, out);
    return {out[0], out[1]};
}

TEST(KernelDenormals, FrameProgramFlushesSubnormalResultsAndOperands) {
    KernelShader& sh = testing::test_shader();
    EXPECT_NE(sh.build_options(SpecularModel::BlinnPhong).find("-cl-denorms-are-zero"),
              std::string::npos);
    for (SpecularModel m : {SpecularModel::BlinnPhong, SpecularModel::Phong}) {
        const Probe p = probe(sh.program(m));
        EXPECT_EQ(p.product, 0.0f) << "a subnormal result was kept: FTZ is off in the kernel";
        EXPECT_EQ(p.operand, 0.0f) << "a subnormal operand was used: DAZ is off in the kernel";
    }
}

TEST(KernelDenormals, WithoutTheFlagTheProbeSeesSubnormals) {
    // The probe can tell: the same program built without -cl-denorms-are-zero keeps them (so the
    // test above would fail if the flag stopped reaching the hardware).
    const Probe p = probe(testing::test_shader().program(SpecularModel::BlinnPhong, false));
    EXPECT_EQ(std::fpclassify(p.product), FP_SUBNORMAL) << p.product;
    EXPECT_EQ(std::fpclassify(p.operand), FP_SUBNORMAL) << p.operand;
    // ... and a flushed run afterwards on the same threads flushes again (PoCL sets the mode
    // per kernel, not once per thread).
    const Probe q = probe(testing::test_shader().program(SpecularModel::BlinnPhong));
    EXPECT_EQ(q.product, 0.0f);
    EXPECT_EQ(q.operand, 0.0f);
}

TEST(KernelDenormals, SpecularPowerNeverReturnsASubnormal) {
    // By construction, for devices that do not flush: x^Ns for bases and exponents whose exact
    // value spans [2^-200, 1] is either 0 or normal, and 0 only below 2^-64 (a negligible S).
    Scene scene;
    DirectionalLight d;
    d.direction = {0, -1, 0};
    d.radiance = glm::vec3(1.0f);
    scene.lights.push_back(d);
    std::vector<testing::GPoint> pts;
    std::vector<double> expected;
    for (int k = 0; k < 400; ++k) {
        testing::GPoint g;
        g.P = {0, 0, 0};
        g.N = {0, 1, 0};
        // V tilted so that N·H = cos(θ/2) falls from 1 toward 0.5 across the points.
        const double theta = 2.0 * std::acos(1.0 - 0.5 * k / 400.0);
        g.V = {float(std::sin(theta)), float(std::cos(theta)), 0};
        g.Ks = glm::vec3(1.0f);
        g.Ns = 200.0f;
        pts.push_back(g);
    }
    const std::vector<glm::vec3> L = testing::shade_points(pts, scene);
    for (size_t i = 0; i < L.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            EXPECT_NE(std::fpclassify(L[i][c]), FP_SUBNORMAL) << "point " << i;
            EXPECT_TRUE(L[i][c] == 0.0f || L[i][c] >= std::ldexp(1.0f, -65)) << "point " << i;
        }
}

}  // namespace
}  // namespace clshade
