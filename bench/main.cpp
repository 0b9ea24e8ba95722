// clshade-bench — Google Benchmark main with the clshade summary (bench_common.h). Every
// bench/*.cpp registers its cases at static initialisation.
//
// Exit status: 0 when every benchmark that ran passed its check; 1 when any check (or setup)
// failed, with the failing "<case>/<impl>" names on stderr, so a script or CI job cannot mistake
// a run with wrong results for a good one.
#include <cstdio>
#include <cstring>
#include <string>

#include "bench/bench_common.h"

int main(int argc, char** argv) {
    // --benchmark_format decides Google Benchmark's own display reporter; read it before
    // Initialize consumes the flags (the last one wins, as in Google Benchmark).
    std::string format = "console";
    for (int i = 1; i < argc; ++i)
        if (std::strncmp(argv[i], "--benchmark_format=", 19) == 0) format = argv[i] + 19;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    std::unique_ptr<benchmark::BenchmarkReporter> inner;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // Google Benchmark 1.7's CSVReporter
    if (format == "json")
        inner = std::make_unique<benchmark::JSONReporter>();
    else if (format == "csv")
        inner = std::make_unique<benchmark::CSVReporter>();
    else
        inner = std::make_unique<benchmark::ConsoleReporter>();
#pragma GCC diagnostic pop
    clshade::bench::SummaryReporter reporter(std::move(inner), format == "console");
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
