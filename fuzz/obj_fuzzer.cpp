// clshade — libFuzzer target for the OBJ reader (loaders/obj_loader.h); docs/reliability.md.
//
// Each input is an OBJ file (in.obj in the scratch folder, beside a small valid MTL library
// m.mtl that `mtllib m.mtl` finds). It is read four ways, which must agree:
//   1. parse_obj, in the reader's normal 64 KB chunks (one chunk for any input libFuzzer makes);
//   2. parse_obj in 7-byte chunks, so that nearly every input crosses chunk and window
//      boundaries and goes through the merge, the exact re-parse and the window growth: the same
//      ObjFile bit for bit, or the same error message;
//   3. load_obj_into (which places faces while it reads) against 4. append_obj(parse_obj(...)):
//      the same Scene, or the same error.
// One thread (CLSHADE_LOAD_THREADS=1): the chunking, not the threads, decides what is computed.
// Every Scene must hold the promises of loaders/scene.h (fuzz/scene_checks.h).
#include <cstdlib>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "fuzz/fuzz_util.h"
#include "fuzz/scene_checks.h"
#include "loaders/obj_loader.h"

using namespace clshade;
using namespace clshade::fuzz;

namespace {

std::string g_path;

std::string difference(const ObjFile& a, const ObjFile& b) {
    if (a.positions.size() != b.positions.size()) return "position count";
    for (size_t i = 0; i < a.positions.size(); ++i)
        if (!same_bits(a.positions[i], b.positions[i]) ||
            a.position_lines[i] != b.position_lines[i])
            return "position " + std::to_string(i);
    if (a.normals.size() != b.normals.size()) return "normal count";
    for (size_t i = 0; i < a.normals.size(); ++i)
        if (!same_bits(a.normals[i], b.normals[i]) || a.normal_lines[i] != b.normal_lines[i])
            return "normal " + std::to_string(i);
    if (a.triangles.size() != b.triangles.size()) return "triangle count";
    for (size_t i = 0; i < a.triangles.size(); ++i) {
        const ObjFile::Tri &s = a.triangles[i], &t = b.triangles[i];
        for (int k = 0; k < 3; ++k)
            if (s.v[k] != t.v[k] || s.vn[k] != t.vn[k]) return "triangle " + std::to_string(i);
        if (s.material != t.material || s.flat != t.flat) return "triangle " + std::to_string(i);
    }
    if (a.materials.size() != b.materials.size()) return "material count";
    for (size_t i = 0; i < a.materials.size(); ++i)
        if (a.materials[i].name != b.materials[i].name) return "material " + std::to_string(i);
    if (a.warnings != b.warnings) return "warnings";
    if (a.dependencies != b.dependencies) return "dependencies";
    return "";
}

std::string difference(const Scene& a, const Scene& b) {
    if (a.positions.size() != b.positions.size()) return "position count";
    for (size_t i = 0; i < a.positions.size(); ++i)
        if (!same_bits(a.positions[i], b.positions[i])) return "position " + std::to_string(i);
    if (a.normals.size() != b.normals.size()) return "normal count";
    for (size_t i = 0; i < a.normals.size(); ++i)
        if (!same_bits(a.normals[i], b.normals[i])) return "normal " + std::to_string(i);
    if (a.triangles.size() != b.triangles.size()) return "triangle count";
    for (size_t i = 0; i < a.triangles.size(); ++i)
        if (!same_bits(a.triangles[i], b.triangles[i])) return "triangle " + std::to_string(i);
    if (a.materials.size() != b.materials.size()) return "material count";
    if (!same_bits(a.bounds.min, b.bounds.min) || !same_bits(a.bounds.max, b.bounds.max) ||
        a.bounds.empty != b.bounds.empty)
        return "bounds";
    if (a.warnings != b.warnings) return "warnings";
    if (a.mesh_count != b.mesh_count) return "mesh count";
    return "";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    ::setenv("CLSHADE_LOAD_THREADS", "1", 1);
    write_file("m.mtl",
               "newmtl red\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\n"
               "newmtl glow\nKe 1 1 1\nd 0.5\nillum 1\n");
    g_path = scratch_dir() + "/in.obj";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (names_another_scratch(data, size)) return 0;  // fuzz_util.h
    write_file("in.obj", data, size);

    ::unsetenv("CLSHADE_LOAD_CHUNK_BYTES");
    ObjFile whole, chunked;
    const Outcome a = expect_clean("parse_obj", [&] { whole = parse_obj(g_path); });
    ::setenv("CLSHADE_LOAD_CHUNK_BYTES", "7", 1);
    const Outcome b =
        expect_clean("parse_obj (7-byte chunks)", [&] { chunked = parse_obj(g_path); });
    check(a.ok == b.ok && a.error == b.error,
          "parse_obj: 64 KB chunks say \"" + (a.ok ? std::string("ok") : a.error) +
              "\", 7-byte chunks \"" + (b.ok ? std::string("ok") : b.error) + "\"");
    if (a.ok) {
        const std::string d = difference(whole, chunked);
        check(d.empty(), "parse_obj: 64 KB and 7-byte chunks differ at " + d);
        check(!whole.triangles.empty(), "parse_obj returned an OBJ without faces");
        for (const ObjFile::Tri& t : whole.triangles)
            for (int k = 0; k < 3; ++k) {
                check(t.v[k] < whole.positions.size(), "parse_obj: a v index out of range");
                check(t.flat || t.vn[k] < whole.normals.size(),
                      "parse_obj: a vn index out of range");
            }
    }

    // Streamed placement (small chunks still set) against parse + append, with a transform
    // that is not the identity, into empty scenes.
    const glm::dmat4 m =
        glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(1, -2, 0.5)), glm::dvec3(2, 2, -1));
    Scene streamed, placed;
    const Outcome c = expect_clean("load_obj_into", [&] { load_obj_into(streamed, g_path, m); });
    ::unsetenv("CLSHADE_LOAD_CHUNK_BYTES");
    if (!a.ok) {
        check(!c.ok && c.error == a.error, "load_obj_into says \"" +
                                               (c.ok ? std::string("ok") : c.error) +
                                               "\", parse_obj \"" + a.error + "\"");
        return 0;
    }
    const Outcome d = expect_clean("append_obj", [&] { append_obj(placed, whole, m); });
    check(c.ok == d.ok && c.error == d.error,
          "load_obj_into says \"" + (c.ok ? std::string("ok") : c.error) +
              "\", append_obj(parse_obj) \"" + (d.ok ? std::string("ok") : d.error) + "\"");
    if (c.ok && d.ok) {
        const std::string diff = difference(streamed, placed);
        check(diff.empty(), "load_obj_into and append_obj(parse_obj) differ at " + diff);
        check_scene(streamed, "load_obj_into");
    }
    return 0;
}
