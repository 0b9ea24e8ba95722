// clshade-bench — batch/<n>: n small scenes (256×256) rendered by one `clshade batch` process
// ("batch") against n `clshade render` processes ("render"), as a user would run them. Both are
// whole processes, so the batch's gain is what it saves: one OpenCL context and program build
// instead of n, and load/raster overlapped with shading. items_per_second is frames per second.
// The check runs both once and requires the same bytes in every output file; a timed run whose
// process fails is counted in the counter failed_runs (0 in an honest result). The summary prints
// the batch/render ratio. Target ≥ 5× from 16 scenes up (docs/batch.md): at 4 scenes the one
// PoCL start-up a batch cannot avoid (≈ 0.3 s: the driver loads LLVM) bounds the gain near 3×,
// so batch/4 is reported without a target, to show that floor.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "bench/bench_common.h"

namespace clshade::bench {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

void spit(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

// A UV sphere (smooth normals) on a floor quad: a few hundred triangles.
std::string sphere_obj() {
    std::ostringstream o;
    const int stacks = 16, slices = 24;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i <= stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const double th = pi * i / stacks, ph = 2 * pi * j / slices;
            const double x = std::sin(th) * std::cos(ph), y = std::cos(th),
                         z = std::sin(th) * std::sin(ph);
            o << "v " << 0.6 * x << " " << 0.6 + 0.6 * y << " " << 0.6 * z << "\nvn " << x << " "
              << y << " " << z << "\n";
        }
    auto idx = [&](int i, int j) { return i * slices + (j % slices) + 1; };
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const int a = idx(i, j), b = idx(i, j + 1), c = idx(i + 1, j + 1), d = idx(i + 1, j);
            o << "f " << a << "//" << a << " " << d << "//" << d << " " << c << "//" << c << "\n";
            o << "f " << a << "//" << a << " " << c << "//" << c << " " << b << "//" << b << "\n";
        }
    const int base = (stacks + 1) * slices;
    o << "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\nf " << base + 4 << " " << base + 3 << " "
      << base + 2 << " " << base + 1 << "\n";
    return o.str();
}

struct BatchCase {
    fs::path dir, clshade;
    int n = 0;
    ~BatchCase() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    std::string scene(int i) const { return (dir / ("s" + std::to_string(i) + ".json")).string(); }
    bool run_batch() const {
        return std::system(("'" + clshade.string() + "' batch '" + (dir / "m.json").string() +
                            "' -o '" + (dir / "batch").string() + "' --quiet")
                               .c_str()) == 0;
    }
    bool run_renders() const {
        for (int i = 0; i < n; ++i)
            if (std::system(("'" + clshade.string() + "' render '" + scene(i) + "' -o '" +
                             (dir / "render" / ("s" + std::to_string(i) + ".png")).string() +
                             "' > /dev/null")
                                .c_str()) != 0)
                return false;
        return true;
    }
};

// n scenes of the same sphere, each with its own key light, and the manifest that names them.
std::shared_ptr<BatchCase> make_case(int n) {
    auto c = std::make_shared<BatchCase>();
    c->n = n;
    std::string tmpl = (fs::temp_directory_path() / "clshade-bench-batch-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) return c;
    c->dir = tmpl;
    c->clshade = fs::read_symlink("/proc/self/exe").parent_path() / "clshade";
    fs::create_directories(c->dir / "render");
    spit(c->dir / "sphere.obj", sphere_obj());
    std::string jobs;
    for (int i = 0; i < n; ++i) {
        const double a = 6.283185307179586 * i / n;
        std::ostringstream s;
        s << R"({"camera": {"position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0], "width": 256, "height": 256},)"
          << R"("meshes": [{"obj": "sphere.obj"}], "ambient": 0.05,)"
          << R"("lights": [{"type": "point", "position": [)" << 3 * std::cos(a) << ", 3, "
          << 3 * std::sin(a)
          << R"(], "intensity": 20}, {"type": "directional", "direction": [-1, -1, -0.5], "radiance": 0.3}]})";
        spit(c->scene(i), s.str());
        jobs += std::string(i ? ",\n" : "") + R"({"scene": "s)" + std::to_string(i) +
                R"(.json", "output": "s)" + std::to_string(i) + R"(.png"})";
    }
    spit(c->dir / "m.json", "{\"jobs\": [\n" + jobs + "]}\n");
    return c;
}

std::string check(const BatchCase& c) {
    if (c.dir.empty()) return "cannot make a temporary folder";
    if (!fs::exists(c.clshade))
        return "no clshade binary beside clshade-bench: " + c.clshade.string();
    if (!c.run_batch()) return "clshade batch failed";
    if (!c.run_renders()) return "clshade render failed";
    for (int i = 0; i < c.n; ++i) {
        const std::string name = "s" + std::to_string(i) + ".png";
        const std::string a = slurp(c.dir / "batch" / name), b = slurp(c.dir / "render" / name);
        if (a.empty() || a != b) return "batch and render differ for " + name;
    }
    return {};
}

void register_batch(int n) {
    const std::string name = "batch/" + std::to_string(n);
    register_checked(
        name, "batch",
        [n] {
            auto c = make_case(n);
            auto impl = std::make_shared<CheckedImpl>();
            impl->check = [c] { return check(*c); };
            impl->counters = {{"failed_runs", 0.0}};
            CheckedImpl* self = impl.get();
            impl->run = [c, self] { self->counters[0].second += c->run_batch() ? 0 : 1; };
            impl->items = n;
            return impl;
        },
        0.5);
    register_checked(
        name, "render",
        [n] {
            auto c = make_case(n);
            auto impl = std::make_shared<CheckedImpl>();
            impl->check = [c] { return check(*c); };
            impl->counters = {{"failed_runs", 0.0}};
            CheckedImpl* self = impl.get();
            impl->run = [c, self] { self->counters[0].second += c->run_renders() ? 0 : 1; };
            impl->items = n;
            return impl;
        },
        0.5);
    register_summary_ratio(name + ": one batch / " + std::to_string(n) + " renders (frames/s)",
                           name, "batch", name, "render", n >= 16 ? 5 : 0);
}

const bool registered = [] {
    for (int n : {4, 16, 64}) register_batch(n);
    return true;
}();

}  // namespace
}  // namespace clshade::bench
