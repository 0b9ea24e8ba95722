// clshade-bench — Google Benchmark main with the clshade summary (bench_common.h). Every
// bench/*.cpp registers its cases at static initialisation.
#include "bench/bench_common.h"

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    clshade::bench::SummaryReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
