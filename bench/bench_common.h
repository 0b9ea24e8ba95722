// clshade-bench — shared helpers for every benchmark file in bench/.
//
// Naming: every benchmark is "<case>/<impl>" (Google Benchmark appends "/real_time": all timings
// are wall-clock, since the work runs on PoCL's or OpenMP's threads, not the calling one).
// items_per_second is evaluations per second: pixel × light for shading cases, pixels for frame
// and raster cases. Each implementation is checked against the reference on its case's data
// before it is timed; one that disagrees reports an error (SkipWithError) instead of a number.
//
// Another bench/*.cpp adds cases with the same helpers: build a ShadeCase (make_shade_case or by
// hand) and call register_shade_case, or call register_checked for any other kind of case. The
// summary printed after the run (SummaryReporter) covers every "<case>/<impl>" benchmark.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/peer_omp.h"
#include "host/gpu/cl_runtime.h"
#include "host/gpu/shader.h"
#include "loaders/scene.h"

namespace clshade::bench {

// The process-wide OpenCL runtime (PoCL's CPU device) and shader, created on first use.
ClRuntime& runtime();
KernelShader& shader();
// The same device with the G-buffer path (ShaderLayout::fused = false): resolve, then shade.
KernelShader& unfused_shader();

// The scene's point, spot and directional lights (environment lights' records too) as the peers
// read them, converted by the host's own packing (cosines, 1/band, ranges).
PeerLights peer_lights(const Scene& scene);

// A G-buffer-like set of shading points in the kernels' plane layout (kernels/clshade_types.h:
// plane p of point i at gbuf[p * stride + i]) plus the lights that shade them.
struct ShadeCase {
    std::string name;         // e.g. "point/256"
    size_t count = 0;         // shading points
    size_t stride = 0;        // count rounded up to the kernel's padding
    std::vector<float> gbuf;  // CLS_PLANE_COUNT * stride floats, zero past count
    Scene scene;              // lights and specular model; ambient (1,1,1) so L = base + Σ
    size_t lights() const { return scene.lights.size(); }
    float plane(int p, size_t i) const { return gbuf[size_t(p) * stride + i]; }
};

struct LightMix {
    int points = 0, spots = 0, directionals = 0;
};

// Deterministic random points (P in [-1,1]³, unit N and V with N·V ≥ 0, Kd, Ks, Ns log-uniform
// in [1, 1000], a small base term) and random lights of the given mix; same seed, same data.
ShadeCase make_shade_case(const std::string& name, size_t count, LightMix mix,
                          SpecularModel model = SpecularModel::BlinnPhong, unsigned seed = 1);

// L of points [0, n) of a case from the scalar double-precision reference (reference::radiance),
// RGB interleaved; `threads` 0 = all cores.
std::vector<double> reference_rgb(const ShadeCase& c, size_t n, int threads = 0);

// SPEC §6 comparison of `rgb` (3 planes of `plane_stride` floats: R, G, B) against the reference
// on points [0, n). Returns "" when max rel ≤ 1e-3, else a message with the worst error.
std::string check_against_reference(const ShadeCase& c, const std::vector<float>& rgb,
                                    size_t plane_stride, size_t n);

// The number of points a slow implementation (reference, naive kernel) runs on: the whole case,
// or fewer so that points × lights ≈ `evals`, at least `at_least`, rounded up to a multiple of
// 128 (every kernel's padding on a CPU) and never more than the case.
size_t subset(const ShadeCase& c, double evals, size_t at_least = 1024);

// A benchmark body that first runs `check` once (returning "" for agreement, else why not) and
// then times `run` (one evaluation of `items` items per call) for as many iterations as Google
// Benchmark asks. Setup (`prepare`) runs once, untimed, before the check.
struct CheckedImpl {
    std::function<void()> prepare;                         // may be empty
    std::function<std::string()> check;                    // "" = agrees with the reference
    std::function<void()> run;                             // the timed work
    double items = 0;                                      // evaluations per run()
    std::vector<std::pair<std::string, double>> counters;  // reported beside items_per_second
    // With register_checked(..., manual_time = true): the seconds of run() that count (set by
    // run() each call, e.g. one stage of a frame); the case's time and items/s are over these.
    double timed_seconds = 0;
};

// Registers "<case_name>/<impl>" around a lazily made CheckedImpl (made on first run, so that
// --benchmark_filter skips the setup of cases it does not run). min_time 0 = the command line's.
void register_checked(const std::string& case_name, const std::string& impl,
                      std::function<std::shared_ptr<CheckedImpl>()> make, double min_time = 0,
                      bool manual_time = false);

// Registers kernel, peer_omp, reference and naive_kernel for a shading case made lazily by
// `make` (shared by the four impls, made once).
void register_shade_case(const std::string& name, std::function<ShadeCase()> make);

// A line of the summary: items/s of <num_case>/<num_impl> over <den_case>/<den_impl>, with the
// target it is compared to (0 = none). Printed when both ran without error; register beside the
// cases (at static initialisation).
void register_summary_ratio(const std::string& label, const std::string& num_case,
                            const std::string& num_impl, const std::string& den_case,
                            const std::string& den_impl, double target = 0);

// Floating-point operations one lane of the shade kernel spends per light of each type
// (counted from kernels/shade.cl, lights.h, brdf.h; see docs/performance.md).
double kernel_flops_per_eval(const Scene& scene);

// The display reporter of clshade-bench: forwards every run to Google Benchmark's own reporter
// for --benchmark_format (console, json or csv: `inner`), and after the run prints, per case,
// evals/s of every impl, the kernel/peer_omp and kernel/reference ratios, the kernel's share of
// the measured FMA peak (benchmark "peak/fma") and the registered ratio lines. The summary goes
// to stdout after a console table, to stderr otherwise (so `--benchmark_format=json` prints JSON
// alone on stdout, as Google Benchmark's compare.py expects).
class SummaryReporter : public benchmark::BenchmarkReporter {
public:
    SummaryReporter(std::unique_ptr<benchmark::BenchmarkReporter> inner, bool summary_to_stdout);
    bool ReportContext(const Context& context) override;
    void ReportRuns(const std::vector<Run>& runs) override;
    void Finalize() override;
    // "<case>/<impl>: <why>" for every benchmark that reported an error (a failed check or a
    // failed setup, SkipWithError), in the order they ran; main() exits non-zero when any did.
    const std::vector<std::string>& failures() const { return failures_; }

private:
    std::unique_ptr<benchmark::BenchmarkReporter> inner_;
    bool summary_to_stdout_;
    std::vector<std::string> failures_;
    struct Row {
        std::string case_name, impl;
        double items_per_second = 0;
        double flops_per_eval = 0;
        std::string error;
    };
    std::vector<Row> rows_;
};

}  // namespace clshade::bench
