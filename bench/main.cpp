// clshade-bench — Google Benchmark main with the clshade summary (bench_common.h). Every
// bench/*.cpp registers its cases at static initialisation.
//
// Exit status: 0 when every benchmark that ran passed its check; 1 when any check (or setup)
// failed, with the failing "<case>/<impl>" names on stderr, so a script or CI job cannot mistake
// a run with wrong results for a good one.
#include <cstdio>

#include "bench/bench_common.h"

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    clshade::bench::SummaryReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    const auto& failures = reporter.failures();
    if (!failures.empty()) {
        std::fprintf(stderr, "clshade-bench: %zu check%s failed:\n", failures.size(),
                     failures.size() == 1 ? "" : "s");
        for (const std::string& f : failures) std::fprintf(stderr, "  FAILED %s\n", f.c_str());
        return 1;
    }
    return 0;
}
