// clshade — libFuzzer target for the batch manifest reader (host/app/batch_manifest.h);
// docs/reliability.md.
//
// Each input is a manifest (in.json in the scratch folder; the scenes it names need not exist:
// read_manifest checks the manifest only). read_manifest must return a flattened batch that keeps
// batch_manifest.h's promises — outputs numbered in order, each written once, inside the output
// folder, a frames job with its frame count of poses — or throw a one-line InputError.
// A manifest that expands to more than kCorpusOutputs images is checked like any other but kept
// out of the corpus (libFuzzer's return -1): a few bytes can ask for up to a million frames
// (kMaxOutputs), each such input takes seconds under ASan, and a corpus left to drift toward them
// slowed the long run from 1,500 executions a second to a few (docs/reliability.md, "Fuzzing").
#include <cmath>
#include <set>
#include <string>

#include "fuzz/fuzz_util.h"
#include "host/app/batch_manifest.h"

using namespace clshade;
using namespace clshade::fuzz;

namespace {
std::string g_path;
constexpr size_t kCorpusOutputs = 10000;

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
// Relative, with no `..` component and a file name.
bool inside_output_folder(const std::string& p) {
    if (p.empty() || p.front() == '/' || p.back() == '/') return false;
    size_t start = 0;
    while (start <= p.size()) {
        size_t end = p.find('/', start);
        if (end == std::string::npos) end = p.size();
        if (p.compare(start, end - start, "..") == 0 && end - start == 2) return false;
        start = end + 1;
    }
    return true;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_path = scratch_dir() + "/in.json";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (names_another_scratch(data, size)) return 0;  // fuzz_util.h
    write_file("in.json", data, size);
    BatchManifest m;
    const Outcome o = expect_clean("read_manifest", [&] { m = read_manifest(g_path); });
    if (!o.ok) return 0;
    check(!m.jobs.empty(), "read_manifest: no jobs");
    std::set<std::string> outputs;
    std::vector<size_t> per_job(m.jobs.size(), 0);
    for (size_t i = 0; i < m.outputs.size(); ++i) {
        const BatchOutput& out = m.outputs[i];
        check(out.index == i, "read_manifest: outputs out of order");
        check(out.job < m.jobs.size(), "read_manifest: an output of no job");
        check(i == 0 || out.job >= m.outputs[i - 1].job, "read_manifest: jobs out of order");
        ++per_job[out.job];
        check(inside_output_folder(out.output),
              "read_manifest: an output outside the output folder: " + out.output);
        check(outputs.insert(out.output).second, "read_manifest: written twice: " + out.output);
        const BatchJob& job = m.jobs[out.job];
        check(out.has_pose == (job.frame_count > 0), "read_manifest: a pose where none belongs");
        if (out.has_pose)
            check(finite(out.pose.position) && finite(out.pose.look_at),
                  "read_manifest: a non-finite camera pose");
    }
    for (size_t j = 0; j < m.jobs.size(); ++j) {
        const BatchJob& job = m.jobs[j];
        check(per_job[j] == (job.frame_count > 0 ? static_cast<size_t>(job.frame_count) : 1),
              "read_manifest: job " + std::to_string(j) + " has the wrong number of outputs");
        check(job.width >= 0 && job.width <= 16384 && job.height >= 0 && job.height <= 16384,
              "read_manifest: a size outside SPEC §2");
        check(std::isfinite(job.exposure) && std::abs(job.exposure) <= 64,
              "read_manifest: exposure outside [-64, 64]");
    }
    return m.outputs.size() > kCorpusOutputs ? -1 : 0;
}
