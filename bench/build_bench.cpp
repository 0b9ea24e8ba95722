// clshade-bench — build/cold and build/warm: the kernel build time of `clshade render`, as a user
// meets it. Each timed run is a whole `clshade render` process (examples/showroom.json at
// 320×180): "cold" with an empty PoCL kernel cache and an empty clshade program-binary cache,
// "warm" with both filled. items_per_second is renders per second; the counters build_ms (what
// ClRuntime::program took, as render reports it) and shade_ms (resolve + shade, which includes
// PoCL's first-launch work-group compile) are the means over the timed runs. The check renders
// cold and then warm and requires the same PNG bytes: a program loaded from the binary cache
// must shade exactly as one built from source.
#include <unistd.h>

#include <cstdio>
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

struct RenderTimes {
    bool ok = false;
    double build_ms = 0, shade_ms = 0;
};

struct BuildCase {
    fs::path dir, clshade, scene;
    ~BuildCase() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    // Empties (cold) or keeps (warm) the two caches under dir, then renders once.
    RenderTimes render(bool cold, const std::string& png = "out.png") const {
        if (cold) {
            std::error_code ec;
            fs::remove_all(dir / "pocl", ec);
            fs::remove_all(dir / "clshade", ec);
        }
        fs::create_directories(dir / "pocl");
        const std::string cmd =
            "POCL_CACHE_DIR='" + (dir / "pocl").string() + "' CLSHADE_CACHE_DIR='" +
            (dir / "clshade").string() + "' '" + clshade.string() + "' render '" + scene.string() +
            "' --width 320 --height 180 -o '" + (dir / png).string() + "' 2>/dev/null";
        RenderTimes t;
        FILE* p = ::popen(cmd.c_str(), "r");
        if (!p) return t;
        char line[1024] = {0};
        std::string out;
        while (std::fgets(line, sizeof line, p)) out += line;
        t.ok = ::pclose(p) == 0;
        // "... shade 14.5 ms (build 4.3 ms, <device>)"
        const size_t s = out.find(", shade "), b = out.find("(build ");
        if (s == std::string::npos || b == std::string::npos)
            t.ok = false;
        else {
            t.shade_ms = std::atof(out.c_str() + s + 8);
            t.build_ms = std::atof(out.c_str() + b + 7);
        }
        return t;
    }
};

std::shared_ptr<BuildCase> make_case() {
    auto c = std::make_shared<BuildCase>();
    std::string tmpl = (fs::temp_directory_path() / "clshade-bench-build-XXXXXX").string();
    if (::mkdtemp(tmpl.data())) c->dir = tmpl;
    c->clshade = fs::read_symlink("/proc/self/exe").parent_path() / "clshade";
    c->scene = fs::path(CLSHADE_SOURCE_DIR) / "examples" / "showroom.json";
    return c;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

std::string check(const BuildCase& c) {
    if (c.dir.empty()) return "cannot make a temporary folder";
    if (!fs::exists(c.clshade))
        return "no clshade binary beside clshade-bench: " + c.clshade.string();
    RenderTimes cold = c.render(true, "cold.png"), warm = c.render(false, "warm.png");
    if (!cold.ok || !warm.ok) return "clshade render failed or printed no build time";
    const std::string a = slurp(c.dir / "cold.png"), b = slurp(c.dir / "warm.png");
    if (a.empty() || a != b) return "a cached program shaded differently from a freshly built one";
    return {};
}

void register_build(bool cold) {
    const std::string name = cold ? "build/cold" : "build/warm";
    register_checked(
        name, "render",
        [cold] {
            auto c = make_case();
            auto impl = std::make_shared<CheckedImpl>();
            impl->check = [c] { return check(*c); };  // leaves the caches filled: warm is ready
            impl->counters = {{"build_ms", 0.0}, {"shade_ms", 0.0}, {"failed_runs", 0.0}};
            auto runs = std::make_shared<double>(0);
            CheckedImpl* self = impl.get();
            impl->run = [c, cold, self, runs] {
                RenderTimes t = c->render(cold);
                *runs += 1;
                auto mean = [&](double& m, double v) { m += (v - m) / *runs; };
                mean(self->counters[0].second, t.build_ms);
                mean(self->counters[1].second, t.shade_ms);
                if (!t.ok) self->counters[2].second += 1;
            };
            impl->items = 1;
            return impl;
        },
        0.5);
}

const bool registered = [] {
    register_build(true);
    register_build(false);
    register_summary_ratio("build: warm / cold clshade render (renders/s)", "build/warm", "render",
                           "build/cold", "render");
    return true;
}();

}  // namespace
}  // namespace clshade::bench
