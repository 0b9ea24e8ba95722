#include "tests/support/kernel_fixture.h"

namespace clshade::testing {

ClRuntime& test_runtime() {
    static ClRuntime rt;
    return rt;
}

KernelShader& test_shader() {
    static KernelShader shader(test_runtime());
    return shader;
}

std::vector<glm::vec3> shade_points(const std::vector<GPoint>& points, const Scene& scene) {
    return shade_points(test_shader(), points, scene);
}

std::vector<glm::vec3> shade_points(KernelShader& sh, const std::vector<GPoint>& points,
                                    const Scene& scene) {
    const size_t stride = std::max<size_t>(
        (points.size() + sh.padding() - 1) / sh.padding() * sh.padding(), sh.padding());
    std::vector<float> g(CLS_PLANE_COUNT * stride, 0.0f);
    for (size_t i = 0; i < points.size(); ++i) {
        const GPoint& p = points[i];
        auto set3 = [&](int plane, const glm::vec3& v) {
            for (int c = 0; c < 3; ++c) g[(plane + c) * stride + i] = v[c];
        };
        set3(CLS_PLANE_PX, p.P);
        set3(CLS_PLANE_NX, p.N);
        set3(CLS_PLANE_VX, p.V);
        set3(CLS_PLANE_KDR, p.Kd);
        set3(CLS_PLANE_KSR, p.Ks);
        g[CLS_PLANE_NS * stride + i] = p.Ns;
        set3(CLS_PLANE_BASER, p.base);
        g[CLS_PLANE_UNLIT * stride + i] = p.unlit ? 1.0f : 0.0f;
        set3(CLS_PLANE_PX_LO, p.P_lo);
        set3(CLS_PLANE_NX_LO, p.N_lo);
    }
    cl::Context& ctx = sh.runtime().context();
    cl::Buffer gbuf(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, g.size() * sizeof(float),
                    g.data());
    cl::Buffer out(ctx, CL_MEM_WRITE_ONLY, 3 * stride * sizeof(float));
    sh.shade_gbuffer(gbuf, stride, pack_lights(scene), scene.specular, out);
    std::vector<float> host(3 * stride);
    sh.runtime().queue().enqueueReadBuffer(out, CL_TRUE, 0, host.size() * sizeof(float),
                                           host.data());
    std::vector<glm::vec3> L(points.size());
    for (size_t i = 0; i < points.size(); ++i)
        L[i] = {host[i], host[stride + i], host[2 * stride + i]};
    return L;
}

}  // namespace clshade::testing
