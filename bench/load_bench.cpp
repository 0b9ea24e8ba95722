// clshade-bench — load/<triangles>: reading a UV-sphere OBJ of about 200k and 2M triangles
// (tests/support/meshes.h add_uv_sphere, written once to a temporary file with `v`, `vt` and `vn`
// and faces as `f a/b/c`: 211 MB for 2M triangles); items = triangles.
// clshade: load_scene, what `clshade info FILE.obj` does (loaders/obj_loader.cpp, all cores).
// tinyobjloader: Debian's libtinyobjloader-dev, tinyobj::LoadObj with triangulation, the way a
// user calls it. Each impl is checked against the other (and the mesh): the same triangle count.
// The ratio line asks clshade for 3x tinyobjloader's triangles per second at 2M (issue 9).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>

#include <tiny_obj_loader.h>

#include "bench/bench_common.h"
#include "common/math.h"
#include "loaders/scene_loader.h"
#include "tests/support/meshes.h"

namespace clshade::bench {
namespace {

namespace fs = std::filesystem;

// The OBJ file of a case, written on first use and removed at exit; with CLSHADE_BENCH_LOAD_DIR
// set, written there as load_<size>.obj and kept (to measure `clshade info` on it, see
// docs/performance.md, "Loading").
struct LoadCase {
    fs::path path;
    bool keep = false;
    size_t triangles = 0;
    std::string error;  // why the file could not be written
    ~LoadCase() {
        std::error_code ec;
        if (!path.empty() && !keep) fs::remove(path, ec);
    }
};

std::shared_ptr<LoadCase> load_case(const std::string& name, int target_triangles) {
    static std::map<std::string, std::shared_ptr<LoadCase>> cases;  // shared by both impls
    auto& c = cases[name];
    if (c) return c;
    c = std::make_shared<LoadCase>();
    Scene mesh;
    meshes::add_uv_sphere(mesh, target_triangles);
    c->triangles = mesh.triangles.size();
    std::string stem = name;
    for (char& ch : stem)
        if (ch == '/') ch = '_';
    if (const char* dir = std::getenv("CLSHADE_BENCH_LOAD_DIR"); dir && *dir) {
        c->path = fs::path(dir) / (stem + ".obj");
        c->keep = true;
    } else {
        c->path = fs::temp_directory_path() /
                  ("clshade-bench-" + stem + "-" + std::to_string(::getpid()) + ".obj");
    }
    std::FILE* f = std::fopen(c->path.c_str(), "wb");
    if (!f) {
        c->error = "cannot write " + c->path.string();
        return c;
    }
    std::string buf;
    char line[160];
    auto put = [&](int n) {
        buf.append(line, static_cast<size_t>(n));
        if (buf.size() > (1u << 20)) {
            std::fwrite(buf.data(), 1, buf.size(), f);
            buf.clear();
        }
    };
    for (const glm::vec3& p : mesh.positions)
        put(std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", p.x, p.y, p.z));
    for (const glm::vec3& p : mesh.positions) {
        const double u = 0.5 + std::atan2(p.z, p.x) / (2.0 * kPi);
        const double v = 0.5 + std::asin(std::clamp(static_cast<double>(p.y), -1.0, 1.0)) / kPi;
        put(std::snprintf(line, sizeof line, "vt %.6f %.6f\n", u, v));
    }
    for (const glm::vec3& n : mesh.normals)
        put(std::snprintf(line, sizeof line, "vn %.6f %.6f %.6f\n", n.x, n.y, n.z));
    for (const Triangle& t : mesh.triangles) {
        const unsigned a = t.vertex[0] + 1, b = t.vertex[1] + 1, d = t.vertex[2] + 1;
        put(std::snprintf(line, sizeof line, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a,
                          t.normal[0] + 1, b, b, t.normal[1] + 1, d, d, t.normal[2] + 1));
    }
    std::fwrite(buf.data(), 1, buf.size(), f);
    if (std::fclose(f) != 0) c->error = "cannot write " + c->path.string();
    return c;
}

size_t clshade_triangles(const LoadCase& c) { return load_scene(c.path.string()).triangles.size(); }

size_t tinyobj_triangles(const LoadCase& c) {
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    const std::string dir = c.path.parent_path().string() + "/";
    if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, c.path.c_str(), dir.c_str(),
                          true))
        return 0;
    size_t n = 0;
    for (const tinyobj::shape_t& s : shapes) n += s.mesh.num_face_vertices.size();
    return n;
}

std::string agreement(const LoadCase& c) {
    if (!c.error.empty()) return c.error;
    const size_t ours = clshade_triangles(c), theirs = tinyobj_triangles(c);
    if (ours == c.triangles && theirs == c.triangles) return "";
    return "triangles: mesh " + std::to_string(c.triangles) + ", clshade " + std::to_string(ours) +
           ", tinyobjloader " + std::to_string(theirs);
}

void register_load(const std::string& name, int target_triangles, double target_ratio) {
    const std::pair<const char*, size_t (*)(const LoadCase&)> impls[] = {
        {"clshade", clshade_triangles}, {"tinyobjloader", tinyobj_triangles}};
    for (const auto& [impl_name, load] : impls) {
        auto* fn = load;
        register_checked(name, impl_name, [name, target_triangles, fn] {
            auto c = load_case(name, target_triangles);
            auto impl = std::make_shared<CheckedImpl>();
            impl->check = [c] { return agreement(*c); };
            impl->run = [c, fn] { benchmark::DoNotOptimize(fn(*c)); };
            impl->items = static_cast<double>(c->triangles);
            std::error_code ec;
            impl->counters = {{"MB", static_cast<double>(fs::file_size(c->path, ec)) / 1e6}};
            return impl;
        });
    }
    register_summary_ratio(name + ": clshade / tinyobjloader (triangles/s)", name, "clshade", name,
                           "tinyobjloader", target_ratio);
}

const bool registered = [] {
    register_load("load/200k", 200000, 0);
    register_load("load/2m", 2000000, 3);
    return true;
}();

}  // namespace
}  // namespace clshade::bench
