#include "bench/bench_common.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include <glm/glm.hpp>

#include "bench/peer_omp.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "reference/reference.h"

namespace clshade::bench {

ClRuntime& runtime() {
    static ClRuntime rt;
    return rt;
}

KernelShader& shader() {
    static KernelShader sh(runtime());
    return sh;
}

KernelShader& unfused_shader() {
    ShaderLayout layout;
    layout.fused = false;
    static KernelShader sh(runtime(), layout);
    return sh;
}

PeerLights peer_lights(const Scene& scene) {
    PackedLights packed = pack_lights(scene);  // the host's own conversion (cosines, 1/band)
    PeerLights L;
    for (const ClsPointLight& p : packed.point) {
        L.px.push_back(p.position_inv_range.s[0]);
        L.py.push_back(p.position_inv_range.s[1]);
        L.pz.push_back(p.position_inv_range.s[2]);
        L.p_inv_range.push_back(p.position_inv_range.s[3]);
        L.pr.push_back(p.intensity.s[0]);
        L.pg.push_back(p.intensity.s[1]);
        L.pb.push_back(p.intensity.s[2]);
    }
    for (const ClsSpotLight& s : packed.spot) {
        L.sx.push_back(s.position_inv_range.s[0]);
        L.sy.push_back(s.position_inv_range.s[1]);
        L.sz.push_back(s.position_inv_range.s[2]);
        L.s_inv_range.push_back(s.position_inv_range.s[3]);
        L.sr.push_back(s.intensity.s[0]);
        L.sg.push_back(s.intensity.s[1]);
        L.sb.push_back(s.intensity.s[2]);
        L.s_cos_total.push_back(s.intensity.s[3]);
        L.sdx.push_back(s.direction.s[0]);
        L.sdy.push_back(s.direction.s[1]);
        L.sdz.push_back(s.direction.s[2]);
        L.s_inv_band.push_back(s.direction.s[3]);
    }
    for (const ClsDirectionalLight& d : packed.directional) {
        L.dx.push_back(d.to_light.s[0]);
        L.dy.push_back(d.to_light.s[1]);
        L.dz.push_back(d.to_light.s[2]);
        L.dr.push_back(d.radiance.s[0]);
        L.dg.push_back(d.radiance.s[1]);
        L.db.push_back(d.radiance.s[2]);
    }
    L.phong = scene.specular == SpecularModel::Phong;
    return L;
}

namespace {

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

double process_cpu_ms() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return 1e3 * (double(u.ru_utime.tv_sec) + double(u.ru_stime.tv_sec)) +
           1e-3 * (double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_usec));
}

glm::vec3 random_unit(std::mt19937& rng) {
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (;;) {
        glm::vec3 v(g(rng), g(rng), g(rng));
        float len = glm::length(v);
        if (len > 1e-3f) return v / len;
    }
}

reference::SurfacePoint surface_point(const ShadeCase& c, size_t i) {
    reference::SurfacePoint s;
    auto v3 = [&](int p) {
        return glm::dvec3(c.plane(p, i), c.plane(p + 1, i), c.plane(p + 2, i));
    };
    s.P = v3(CLS_PLANE_PX);
    s.N = v3(CLS_PLANE_NX);
    s.V = v3(CLS_PLANE_VX);
    s.Kd = v3(CLS_PLANE_KDR);
    s.Ks = v3(CLS_PLANE_KSR);
    s.Ka = v3(CLS_PLANE_BASER);  // the scene's ambient is 1, so Ka∘Ia + Ke = base
    s.Ke = glm::dvec3(0.0);
    s.Ns = c.plane(CLS_PLANE_NS, i);
    s.illum = 2;
    return s;
}

// One "<case>/<impl>" at a time is alive: the benchmark being run. Dropping the previous one
// frees its G-buffer and device buffers before the next case is made.
struct ImplSlot {
    std::string key;
    std::shared_ptr<CheckedImpl> impl;
    std::string error;
};
ImplSlot& impl_slot() {
    static ImplSlot slot;
    return slot;
}

struct CaseSlot {
    std::string name;
    std::shared_ptr<const ShadeCase> c;
};
CaseSlot& case_slot() {
    static CaseSlot slot;
    return slot;
}

std::shared_ptr<const ShadeCase> get_case(const std::string& name,
                                          const std::function<ShadeCase()>& make) {
    CaseSlot& s = case_slot();
    if (s.name != name || !s.c) {
        s.c.reset();
        s.c = std::make_shared<const ShadeCase>(make());
        s.name = name;
    }
    return s.c;
}

// 3 planes of `plane_stride` floats -> what compare_images reads.
ShadedImage as_image(const std::vector<float>& rgb, size_t plane_stride, size_t n) {
    ShadedImage img;
    img.width = static_cast<int>(n);
    img.height = 1;
    img.rgb.resize(n * 3);
    img.covered.assign(n, 1);
    for (size_t i = 0; i < n; ++i)
        for (int ch = 0; ch < 3; ++ch) img.rgb[i * 3 + ch] = rgb[ch * plane_stride + i];
    return img;
}

std::vector<float> read_planes(const cl::Buffer& out, size_t stride) {
    std::vector<float> host(3 * stride);
    runtime().queue().enqueueReadBuffer(out, CL_TRUE, 0, host.size() * sizeof(float), host.data());
    return host;
}

// kernels/naive.cl: one work-item a point, a plain loop over the lights (the baseline).
cl::Program& naive_program(SpecularModel model) {
    std::string options = model == SpecularModel::Phong ? "-DCLS_SPECULAR_PHONG" : "";
    std::vector<std::string> files = common_kernel_files();
    files.push_back("naive.cl");
    return runtime().program(files, options);
}

}  // namespace

ShadeCase make_shade_case(const std::string& name, size_t count, LightMix mix, SpecularModel model,
                          unsigned seed) {
    ShadeCase c;
    c.name = name;
    c.count = count;
    c.stride = std::max(round_up(count, shader().padding()), shader().padding());
    c.gbuf.assign(size_t(CLS_PLANE_COUNT) * c.stride, 0.0f);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    auto set3 = [&](int p, size_t i, glm::vec3 v) {
        for (int ch = 0; ch < 3; ++ch) c.gbuf[size_t(p + ch) * c.stride + i] = v[ch];
    };
    for (size_t i = 0; i < count; ++i) {
        glm::vec3 P(2 * u01(rng) - 1, 2 * u01(rng) - 1, 2 * u01(rng) - 1);
        glm::vec3 N = random_unit(rng), V = random_unit(rng);
        if (glm::dot(N, V) < 0) N = -N;  // two-sided shading: N faces the eye (SPEC §3.1)
        set3(CLS_PLANE_PX, i, P);
        set3(CLS_PLANE_NX, i, N);
        set3(CLS_PLANE_VX, i, V);
        set3(CLS_PLANE_KDR, i, glm::vec3(u01(rng), u01(rng), u01(rng)) * 0.8f);
        set3(CLS_PLANE_KSR, i, glm::vec3(u01(rng), u01(rng), u01(rng)) * 0.5f);
        c.gbuf[size_t(CLS_PLANE_NS) * c.stride + i] = std::exp(u01(rng) * std::log(1000.0f));
        set3(CLS_PLANE_BASER, i, glm::vec3(u01(rng), u01(rng), u01(rng)) * 0.05f);
    }
    Scene& s = c.scene;
    s.specular = model;
    s.ambient = glm::vec3(1.0f);
    auto shell_point = [&] { return random_unit(rng) * (2.0f + 2.0f * u01(rng)); };
    auto maybe_range = [&] { return u01(rng) < 0.25f ? 2.0f + 4.0f * u01(rng) : 0.0f; };
    for (int i = 0; i < mix.points; ++i) {
        PointLight l;
        l.position = shell_point();
        l.intensity = glm::vec3(1 + 9 * u01(rng), 1 + 9 * u01(rng), 1 + 9 * u01(rng));
        l.range = maybe_range();
        s.lights.push_back(l);
    }
    for (int i = 0; i < mix.spots; ++i) {
        SpotLight l;
        l.position = shell_point();
        glm::vec3 target(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
        l.direction = glm::normalize(target - l.position);
        l.intensity = glm::vec3(1 + 19 * u01(rng), 1 + 19 * u01(rng), 1 + 19 * u01(rng));
        l.total_width_deg = 20 + 50 * u01(rng);
        l.falloff_start_deg = l.total_width_deg * (0.3f + 0.7f * u01(rng));
        l.range = maybe_range();
        s.lights.push_back(l);
    }
    for (int i = 0; i < mix.directionals; ++i) {
        DirectionalLight l;
        l.direction = random_unit(rng);
        l.radiance =
            glm::vec3(0.1f + 0.9f * u01(rng), 0.1f + 0.9f * u01(rng), 0.1f + 0.9f * u01(rng));
        s.lights.push_back(l);
    }
    return c;
}

std::vector<double> reference_rgb(const ShadeCase& c, size_t n, int threads) {
    std::vector<double> rgb(n * 3);
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (size_t i = size_t(t); i < n; i += size_t(threads)) {
                glm::dvec3 L = reference::radiance(surface_point(c, i), c.scene);
                for (int ch = 0; ch < 3; ++ch) rgb[i * 3 + ch] = L[ch];
            }
        });
    for (std::thread& th : pool) th.join();
    return rgb;
}

std::string check_against_reference(const ShadeCase& c, const std::vector<float>& rgb,
                                    size_t plane_stride, size_t n) {
    reference::Image ref;
    ref.width = static_cast<int>(n);
    ref.height = 1;
    ref.rgb = reference_rgb(c, n);
    ref.covered.assign(n, 1);
    ValidationMetrics m = compare_images(as_image(rgb, plane_stride, n), ref, 1e-3);
    if (m.pass) return "";
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "disagrees with the reference: max rel %.3g at point %d (%zu of %zu points fail)",
                  m.max_rel_err, m.worst_x, m.failing_pixels, n);
    return msg;
}

size_t subset(const ShadeCase& c, double evals, size_t at_least) {
    double per_light = evals / double(std::max<size_t>(1, c.lights()));
    size_t n = std::max(at_least, static_cast<size_t>(per_light));
    return std::min(c.count, round_up(n, 128));
}

void register_checked(const std::string& case_name, const std::string& impl,
                      std::function<std::shared_ptr<CheckedImpl>()> make, double min_time,
                      bool manual_time) {
    const std::string key = case_name + "/" + impl;
    auto* b =
        benchmark::RegisterBenchmark(key.c_str(), [key, make, manual_time](benchmark::State& st) {
            ImplSlot& slot = impl_slot();
            if (slot.key != key) {
                slot.impl.reset();
                slot.key = key;
                slot.error.clear();
                try {
                    slot.impl = make();
                    if (slot.impl->prepare) slot.impl->prepare();
                    if (slot.impl->check) slot.error = slot.impl->check();
                } catch (const std::exception& e) {
                    slot.error = std::string("setup failed: ") + e.what();
                }
            }
            if (!slot.error.empty()) {
                st.SkipWithError(slot.error.c_str());
                return;
            }
            CheckedImpl& impl_ref = *slot.impl;
            const double cpu0 = process_cpu_ms();
            for (auto _ : st) {
                impl_ref.run();
                if (manual_time) st.SetIterationTime(impl_ref.timed_seconds);
            }
            // CPU time of the whole process (every PoCL and OpenMP thread) a run: on a machine
            // shared with other work, wall time grows with the load and this does not.
            st.counters["cpu_ms"] =
                (process_cpu_ms() - cpu0) / double(std::max<int64_t>(st.iterations(), 1));
            st.SetItemsProcessed(static_cast<int64_t>(double(st.iterations()) * impl_ref.items));
            for (const auto& [name, value] : impl_ref.counters) st.counters[name] = value;
        });
    if (manual_time)
        b->UseManualTime();
    else
        b->UseRealTime();
    b->Unit(benchmark::kMillisecond);
    if (min_time > 0) b->MinTime(min_time);
}

void register_shade_case(const std::string& name, std::function<ShadeCase()> make) {
    // kernel: KernelShader::shade_gbuffer, the path render and validate take.
    register_checked(name, "kernel", [name, make] {
        auto c = get_case(name, make);
        auto impl = std::make_shared<CheckedImpl>();
        struct State {
            cl::Buffer gbuf, out;
            DeviceLights lights;
        };
        auto s = std::make_shared<State>();
        impl->prepare = [c, s] {
            cl::Context& ctx = runtime().context();
            s->gbuf =
                cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           c->gbuf.size() * sizeof(float), const_cast<float*>(c->gbuf.data()));
            s->out = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, 3 * c->stride * sizeof(float));
            s->lights = shader().upload(pack_lights(c->scene));
        };
        impl->check = [c, s] {
            shader().shade_gbuffer(s->gbuf, c->stride, s->lights, c->scene.specular, s->out);
            return check_against_reference(*c, read_planes(s->out, c->stride), c->stride,
                                           subset(*c, 16e6, 4096));
        };
        impl->run = [c, s] {
            shader().shade_gbuffer(s->gbuf, c->stride, s->lights, c->scene.specular, s->out);
        };
        impl->items = double(c->stride) * double(c->lights());
        impl->counters = {{"flops_per_eval", kernel_flops_per_eval(c->scene)},
                          {"points", double(c->stride)}};
        return impl;
    });
    // peer_omp: the same shading as C++ with OpenMP (bench/peer_omp.cpp); peer_omp_fastpow: the
    // same with the kernel's kind of pow, to show how much of the gap is the pow.
    for (bool poly_pow : {false, true}) {
        register_checked(name, poly_pow ? "peer_omp_fastpow" : "peer_omp", [name, make, poly_pow] {
            auto c = get_case(name, make);
            auto impl = std::make_shared<CheckedImpl>();
            auto lights = std::make_shared<PeerLights>(peer_lights(c->scene));
            auto out = std::make_shared<std::vector<float>>(3 * c->stride);
            impl->run = [c, lights, out, poly_pow] {
                peer_omp_shade(c->gbuf.data(), c->stride, c->stride, *lights, out->data(), 0,
                               poly_pow);
            };
            impl->check = [c, out, run = impl->run] {
                run();
                return check_against_reference(*c, *out, c->stride, subset(*c, 16e6, 4096));
            };
            impl->items = double(c->stride) * double(c->lights());
            impl->counters = {{"points", double(c->stride)}};
            return impl;
        });
    }
    // reference: reference::radiance per point, one thread, on a subset.
    register_checked(name, "reference", [name, make] {
        auto c = get_case(name, make);
        auto impl = std::make_shared<CheckedImpl>();
        const size_t n = subset(*c, 4e6);
        auto points = std::make_shared<std::vector<reference::SurfacePoint>>();
        auto out = std::make_shared<std::vector<double>>(n * 3);
        impl->prepare = [c, points, n] {
            for (size_t i = 0; i < n; ++i) points->push_back(surface_point(*c, i));
        };
        impl->run = [c, points, out] {
            for (size_t i = 0; i < points->size(); ++i) {
                glm::dvec3 L = reference::radiance((*points)[i], c->scene);
                for (int ch = 0; ch < 3; ++ch) (*out)[i * 3 + ch] = L[ch];
            }
            benchmark::DoNotOptimize(out->data());
        };
        // The reference is the reference: check that one thread gives bit for bit what the
        // threaded check path gives (its determinism).
        impl->check = [c, out, n, run = impl->run] {
            run();
            return reference_rgb(*c, n) == *out ? std::string()
                                                : std::string("reference is not deterministic");
        };
        impl->items = double(n) * double(c->lights());
        impl->counters = {{"points", double(n)}};
        return impl;
    });
    // naive_kernel: kernels/naive.cl, one work-item a point, on a subset.
    register_checked(name, "naive_kernel", [name, make] {
        auto c = get_case(name, make);
        auto impl = std::make_shared<CheckedImpl>();
        const size_t n = subset(*c, 16e6);
        struct State {
            cl::Buffer gbuf, out;
            DeviceLights lights;
            cl::Kernel kernel;
        };
        auto s = std::make_shared<State>();
        impl->prepare = [c, s, n] {
            cl::Context& ctx = runtime().context();
            s->gbuf =
                cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           c->gbuf.size() * sizeof(float), const_cast<float*>(c->gbuf.data()));
            s->out = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, 3 * c->stride * sizeof(float));
            s->lights = shader().upload(pack_lights(c->scene));
            s->kernel = cl::Kernel(naive_program(c->scene.specular), "shade_naive");
            s->kernel.setArg(0, s->gbuf);
            s->kernel.setArg(1, static_cast<cl_uint>(c->stride));
            s->kernel.setArg(2, static_cast<cl_uint>(n));
            s->kernel.setArg(3, s->lights.point);
            s->kernel.setArg(4, s->lights.point_count);
            s->kernel.setArg(5, s->lights.spot);
            s->kernel.setArg(6, s->lights.spot_count);
            s->kernel.setArg(7, s->lights.directional);
            s->kernel.setArg(8, s->lights.directional_count);
            s->kernel.setArg(9, s->out);
        };
        impl->run = [s, n] {
            runtime().queue().enqueueNDRangeKernel(s->kernel, cl::NullRange, cl::NDRange(n),
                                                   cl::NullRange);
            runtime().queue().finish();
        };
        impl->check = [c, s, n, run = impl->run] {
            run();
            return check_against_reference(*c, read_planes(s->out, c->stride), c->stride, n);
        };
        impl->items = double(n) * double(c->lights());
        impl->counters = {{"points", double(n)}};
        return impl;
    });
}

namespace {
// Per lane and light; each named after the kernel function it counts (docs/performance.md has
// the tally line by line). The per-pixel work outside the light loop (N·V, the final sums) is
// left out: at 256 lights it is under 0.1% of the total.
constexpr double kFlopsBlinnPhong = 18;
constexpr double kFlopsPhong = 4;
constexpr double kFlopsSpecPow = 29;
constexpr double kFlopsAccumulate = 25;
}  // namespace

// Counted by hand from the kernel source, per lane and light: a floating-point add, subtract,
// multiply, min, max or compare is 1, an FMA 2 (what the FMA-peak loop counts too); integer and
// bit operations, selects and conversions are not counted. See docs/performance.md.
double kernel_flops_per_eval(const Scene& scene) {
    const bool phong = scene.specular == SpecularModel::Phong;
    const double specular = phong ? kFlopsPhong : kFlopsBlinnPhong;
    double total = 0, n = 0;
    for (const Light& l : scene.lights) {
        const double incident =
            std::visit([](const auto& t) { return t.kernel_flops(); }, l.params);
        total += incident + specular + kFlopsSpecPow + kFlopsAccumulate;
        n += 1;
    }
    return n > 0 ? total / n : 0;
}

namespace {
struct SummaryRatio {
    std::string label, num_case, num_impl, den_case, den_impl;
    double target;
};
std::vector<SummaryRatio>& summary_ratios() {
    static std::vector<SummaryRatio> ratios;
    return ratios;
}
}  // namespace

void register_summary_ratio(const std::string& label, const std::string& num_case,
                            const std::string& num_impl, const std::string& den_case,
                            const std::string& den_impl, double target) {
    summary_ratios().push_back({label, num_case, num_impl, den_case, den_impl, target});
}

SummaryReporter::SummaryReporter(std::unique_ptr<benchmark::BenchmarkReporter> inner,
                                 bool summary_to_stdout)
    : inner_(std::move(inner)), summary_to_stdout_(summary_to_stdout) {}

bool SummaryReporter::ReportContext(const Context& context) {
    inner_->SetOutputStream(&GetOutputStream());
    inner_->SetErrorStream(&GetErrorStream());
    return inner_->ReportContext(context);
}

void SummaryReporter::ReportRuns(const std::vector<Run>& runs) {
    inner_->ReportRuns(runs);
    for (const Run& r : runs) {
        if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "mean") continue;
        std::string name = r.run_name.function_name;
        size_t slash = name.rfind('/');
        Row row;
        row.case_name = slash == std::string::npos ? name : name.substr(0, slash);
        row.impl = slash == std::string::npos ? "" : name.substr(slash + 1);
        if (r.error_occurred) {
            row.error = r.error_message;
            // Kept apart from rows_ (where a later run of the same name replaces an earlier one):
            // a failure is never overwritten.
            const std::string failure = name + ": " + r.error_message;
            if (std::find(failures_.begin(), failures_.end(), failure) == failures_.end())
                failures_.push_back(failure);
        }
        if (auto it = r.counters.find("items_per_second"); it != r.counters.end())
            row.items_per_second = it->second.value;
        if (auto it = r.counters.find("flops_per_eval"); it != r.counters.end())
            row.flops_per_eval = it->second.value;
        auto same = std::find_if(rows_.begin(), rows_.end(), [&](const Row& o) {
            return o.case_name == row.case_name && o.impl == row.impl;
        });
        if (same != rows_.end())
            *same = row;
        else
            rows_.push_back(row);
    }
}

void SummaryReporter::Finalize() {
    inner_->Finalize();
    double peak = 0;
    std::vector<std::string> cases, impls;
    for (const Row& r : rows_) {
        if (r.case_name == "peak" && r.impl == "fma") {
            peak = r.items_per_second;
            continue;
        }
        if (std::find(cases.begin(), cases.end(), r.case_name) == cases.end())
            cases.push_back(r.case_name);
        if (std::find(impls.begin(), impls.end(), r.impl) == impls.end()) impls.push_back(r.impl);
    }
    if (cases.empty()) return;
    auto find = [&](const std::string& c, const std::string& i) -> const Row* {
        for (const Row& r : rows_)
            if (r.case_name == c && r.impl == i) return &r;
        return nullptr;
    };
    std::fflush(stdout);
    GetOutputStream().flush();
    FILE* f = summary_to_stdout_ ? stdout : stderr;
    std::fprintf(
        f,
        "\nSummary: items/s (evaluations: pixel x light for shading, pixels for frame/raster)\n");
    if (peak > 0) std::fprintf(f, "FMA peak (all cores, measured): %.1f GFLOP/s\n", peak * 1e-9);
    std::vector<int> width;
    for (const std::string& i : impls) width.push_back(std::max<int>(12, int(i.size())));
    std::fprintf(f, "%-28s", "case");
    for (size_t i = 0; i < impls.size(); ++i)
        std::fprintf(f, " %*s", width[i] + 1, impls[i].c_str());
    std::fprintf(f, " %12s %12s %10s\n", "kern/peer", "kern/ref", "kern%peak");
    for (const std::string& c : cases) {
        std::fprintf(f, "%-28s", c.c_str());
        for (size_t i = 0; i < impls.size(); ++i) {
            const Row* r = find(c, impls[i]);
            if (!r)
                std::fprintf(f, " %*s", width[i] + 1, "-");
            else if (!r->error.empty())
                std::fprintf(f, " %*s", width[i] + 1, "FAILED");
            else
                std::fprintf(f, " %*.4gM", width[i], r->items_per_second * 1e-6);
        }
        const Row* k = find(c, "kernel");
        auto ratio = [&](const char* other) {
            const Row* o = find(c, other);
            if (!k || !o || !k->error.empty() || !o->error.empty() || o->items_per_second <= 0)
                std::fprintf(f, " %12s", "-");
            else
                std::fprintf(f, " %11.2fx", k->items_per_second / o->items_per_second);
        };
        ratio("peer_omp");
        ratio("reference");
        if (k && k->error.empty() && peak > 0 && k->flops_per_eval > 0)
            std::fprintf(f, " %9.1f%%", 100.0 * k->items_per_second * k->flops_per_eval / peak);
        else
            std::fprintf(f, " %10s", "-");
        std::fprintf(f, "\n");
    }
    for (const Row& r : rows_)
        if (!r.error.empty())
            std::fprintf(f, "FAILED %s/%s: %s\n", r.case_name.c_str(), r.impl.c_str(),
                         r.error.c_str());
    for (const SummaryRatio& q : summary_ratios()) {
        const Row *a = find(q.num_case, q.num_impl), *b = find(q.den_case, q.den_impl);
        if (!a || !b || !a->error.empty() || !b->error.empty() || b->items_per_second <= 0)
            continue;
        const double ratio = a->items_per_second / b->items_per_second;
        std::fprintf(f, "ratio %s: %.2fx", q.label.c_str(), ratio);
        if (q.target > 0)
            std::fprintf(f, " (target >= %gx: %s)", q.target,
                         ratio >= q.target ? "met" : "NOT met");
        std::fprintf(f, "\n");
    }
    std::fflush(f);
}

}  // namespace clshade::bench
