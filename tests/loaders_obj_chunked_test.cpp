// clshade — the chunked, multi-threaded OBJ reader (loaders/obj_loader.cpp, issue 9) against the
// one-line-at-a-time reader it replaced, kept below verbatim as `legacy` (with reject_binary, which
// text_lines.cpp now builds on its chunk scanner): every generated file, valid or mutated, must
// give the same ObjFile bit for bit, or the same error message, whatever the chunk size and the
// thread count (CLSHADE_LOAD_CHUNK_BYTES, CLSHADE_LOAD_THREADS); load_obj_into (which places
// faces while it reads) and append_obj(parse_obj(...)) must give the Scene the legacy
// append_obj(parse_obj(...)) gives, or its error.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "common/errors.h"
#include "loaders/obj_loader.h"
#include "loaders/text_lines.h"
#include "loaders/triangulate.h"
#include "loaders_test_util.h"

namespace clshade {
namespace legacy {

// ---- the reader before issue 9 (loaders/obj_loader.cpp at 0443d1d): parse_obj and append_obj ----

void reject_binary(const std::string& path, const std::string& content) {
    size_t line = 1;
    for (size_t i = 0; i < content.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(content[i]);
        if (c == '\n') {
            ++line;
            continue;
        }
        const bool control =
            (c < 0x20 && c != '\t' && c != '\r' && c != '\v' && c != '\f') || c == 0x7F;
        if (control) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "0x%02X", c);
            throw InputError(path, "line " + std::to_string(line),
                             std::string("binary (non-text) content: byte ") + hex + " at offset " +
                                 std::to_string(i));
        }
    }
}

namespace {

namespace fs = std::filesystem;

constexpr long long kNone = -1;

struct FaceRef {
    long long v;   // 0-based, or a positive index still to check against the final count
    long long vn;  // 0-based, or kNone
    long long vt;  // 0-based, or kNone
};

struct Face {
    size_t line;
    size_t first_ref, count;
    int material_slot;  // index into ObjParser::material_names_, or -1 for none
    bool flat;          // some corner has no `vn`
};

class ObjParser {
public:
    ObjParser(const std::string& path, const MtlReader& read_mtl)
        : path_(path), folder_(fs::path(path).parent_path()), read_mtl_(read_mtl) {
        obj_.path = path;
    }

    ObjFile parse();

private:
    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_, "line " + std::to_string(line), what);
    }
    void warn(const std::string& what) { push_warning(path_ + ": " + what); }
    void warn(size_t line, const std::string& what) {
        push_warning(path_ + ": line " + std::to_string(line) + ": " + what);
    }
    void push_warning(const std::string& w) {
        for (const std::string& old : obj_.warnings)
            if (old == w) return;
        obj_.warnings.push_back(w);
    }

    double number(size_t line, const char* what, const std::string& tok) const {
        double v = 0.0;
        if (!text::parse_double(tok, v))
            fail(line, std::string(what) + ": '" + tok + "' is not a number");
        if (!std::isfinite(v))
            fail(line, std::string(what) + ": " + tok + " is not finite (NaN or infinity)");
        return v;
    }

    void parse_line(const text::Line& line);
    void parse_face(size_t line, const std::vector<std::string>& t);
    long long index(size_t line, const std::string& tok, size_t count, const char* what) const;
    void load_mtllib(size_t line, const std::string& rest);
    std::vector<size_t> resolve_materials();
    void triangulate(const std::vector<size_t>& slot_material);

    std::string path_;
    fs::path folder_;
    const MtlReader& read_mtl_;
    ObjFile obj_;  // positions, normals and their lines are filled as the lines are read

    size_t vt_count_ = 0;
    std::vector<FaceRef> refs_;
    std::vector<Face> faces_;

    // Materials: names met in `usemtl` (slots), and the ones this OBJ's MTLs define.
    std::vector<std::string> material_names_;
    std::map<std::string, int> material_slot_;
    int current_slot_ = -1;
    std::map<std::string, size_t> defined_;  // name -> index into obj_.materials
    std::set<std::string> loaded_mtl_;
    bool missing_mtl_ = false;
    std::set<std::string> ignored_keywords_;
};

long long ObjParser::index(size_t line, const std::string& tok, size_t count,
                           const char* what) const {
    long long i = 0;
    if (!text::parse_int(tok, i))
        fail(line, std::string("face ") + what + " index '" + tok + "' is not an integer");
    if (i == 0) fail(line, std::string("face ") + what + " index 0 (OBJ indices start at 1)");
    if (i < 0) {                                 // relative: -1 is the latest one defined
        if (i < -static_cast<long long>(count))  // (never negate i: it may be LLONG_MIN)
            fail(line, std::string("face ") + what + " index " + tok + " is out of range (only " +
                           std::to_string(count) + " defined before this line)");
        return static_cast<long long>(count) + i;
    }
    return i - 1;  // checked against the final count once the file is read
}

void ObjParser::parse_face(size_t line, const std::vector<std::string>& t) {
    if (t.size() < 4)
        fail(line, "a face needs at least 3 vertices, got " + std::to_string(t.size() - 1));
    Face f{line, refs_.size(), 0, current_slot_, false};
    for (size_t k = 1; k < t.size(); ++k) {
        const std::string& tok = t[k];
        if (tok[0] == '#') break;  // trailing comment
        // v | v/vt | v//vn | v/vt/vn
        std::vector<std::string> parts;
        size_t start = 0;
        for (;;) {
            size_t slash = tok.find('/', start);
            parts.push_back(
                tok.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
            if (slash == std::string::npos) break;
            start = slash + 1;
        }
        if (parts.size() > 3) fail(line, "face vertex '" + tok + "' has more than 3 parts");
        FaceRef r{index(line, parts[0], obj_.positions.size(), "vertex"), kNone, kNone};
        if (parts.size() == 2 && parts[1].empty())
            fail(line, "face vertex '" + tok + "' has an empty texture index");
        if (parts.size() >= 2 && !parts[1].empty())
            r.vt = index(line, parts[1], vt_count_, "texture");
        if (parts.size() == 3) {
            if (parts[2].empty()) fail(line, "face vertex '" + tok + "' has an empty normal index");
            r.vn = index(line, parts[2], obj_.normals.size(), "normal");
        }
        if (r.vn == kNone) f.flat = true;
        refs_.push_back(r);
        ++f.count;
    }
    if (f.count < 3) fail(line, "a face needs at least 3 vertices, got " + std::to_string(f.count));
    faces_.push_back(f);
}

void ObjParser::load_mtllib(size_t line, const std::string& rest) {
    if (rest.empty()) {
        warn(line, "mtllib without a file name is ignored");
        return;
    }
    // Several libraries may share one line; a single name with spaces is taken whole if it exists.
    std::vector<std::string> names;
    std::error_code ec;
    if (rest.find_first_of(" \t") != std::string::npos) {
        const fs::path whole = folder_ / rest;
        obj_.dependencies.push_back(whole.lexically_normal().string());  // its existence decides
        if (fs::is_regular_file(whole, ec)) names.push_back(rest);
    }
    if (names.empty()) names = text::tokens(rest);
    for (const std::string& name : names) {
        const std::string resolved =
            (fs::path(name).is_absolute() ? fs::path(name) : folder_ / name)
                .lexically_normal()
                .string();
        if (!loaded_mtl_.insert(resolved).second) continue;
        obj_.dependencies.push_back(resolved);
        if (!fs::is_regular_file(resolved, ec)) {
            warn(line, "material library '" + name + "' not found (looked for " + resolved +
                           "); its materials fall back to the default material");
            missing_mtl_ = true;
            continue;
        }
        std::shared_ptr<const MtlFile> mtl =
            read_mtl_ ? read_mtl_(resolved) : std::make_shared<const MtlFile>(parse_mtl(resolved));
        for (const std::string& w : mtl->warnings) push_warning(w);
        for (const Material& m : mtl->materials) {
            if (defined_.count(m.name)) continue;  // the first library to define a name wins
            defined_[m.name] = obj_.materials.size();
            obj_.materials.push_back(m);
        }
    }
}

void ObjParser::parse_line(const text::Line& line) {
    const std::vector<std::string> t = text::tokens(line.text);
    if (t.empty() || t[0][0] == '#') return;
    const std::string& key = t[0];
    const size_t n = line.number;

    auto count_numbers = [&]() {  // tokens after the keyword, up to a trailing comment
        size_t c = 0;
        while (1 + c < t.size() && t[1 + c][0] != '#') ++c;
        return c;
    };

    if (key == "v") {
        const size_t c = count_numbers();
        if (c < 3 || c > 7)
            fail(n,
                 "v: expected 3 to 7 numbers (x y z [w] or x y z r g b), got " + std::to_string(c));
        glm::dvec3 p;
        for (size_t i = 0; i < c; ++i) {
            double x = number(n, "v", t[1 + i]);
            if (i < 3) p[static_cast<int>(i)] = x;
        }
        obj_.positions.push_back(p);
        obj_.position_lines.push_back(n);
    } else if (key == "vn") {
        const size_t c = count_numbers();
        if (c != 3) fail(n, "vn: expected 3 numbers, got " + std::to_string(c));
        glm::dvec3 d;
        for (int i = 0; i < 3; ++i) d[i] = number(n, "vn", t[1 + static_cast<size_t>(i)]);
        obj_.normals.push_back(d);
        obj_.normal_lines.push_back(n);
    } else if (key == "vt") {
        const size_t c = count_numbers();
        if (c < 1 || c > 3) fail(n, "vt: expected 1 to 3 numbers, got " + std::to_string(c));
        glm::dvec2 uv(0.0);  // u [v [w]]: v = 0 where only u is given (issue 14)
        for (size_t i = 0; i < c; ++i) {
            const double x = number(n, "vt", t[1 + i]);
            if (i < 2) uv[static_cast<int>(i)] = x;
        }
        obj_.texcoords.push_back(uv);
        ++vt_count_;
    } else if (key == "f" || key == "fo") {
        parse_face(n, t);
    } else if (key == "usemtl") {
        const std::string name = text::rest_after_keyword(line.text);
        auto it = material_slot_.find(name);
        if (it == material_slot_.end()) {
            it = material_slot_.emplace(name, static_cast<int>(material_names_.size())).first;
            material_names_.push_back(name);
        }
        current_slot_ = it->second;
    } else if (key == "mtllib") {
        load_mtllib(n, text::rest_after_keyword(line.text));
    } else if (key == "g" || key == "o" || key == "s" || key == "mg" || key == "usemap" ||
               key == "maplib" || key == "shadow_obj" || key == "trace_obj" || key == "lod" ||
               key == "bevel" || key == "c_interp" || key == "d_interp") {
        // Grouping and display state: no effect on the flattened triangle soup.
    } else if (ignored_keywords_.insert(key).second) {
        // l, p, vp, curv, surf, ... or an unknown statement: ignored, said once per keyword.
        std::string shown = key.size() > 32 ? key.substr(0, 32) + "..." : key;
        warn(n, "'" + shown + "' statements are not supported and are ignored");
    }
}

// slot (a `usemtl` name) -> index into obj_.materials, or ObjFile::kNone for the default.
std::vector<size_t> ObjParser::resolve_materials() {
    std::vector<size_t> local(material_names_.size(), ObjFile::kNone);
    for (size_t s = 0; s < material_names_.size(); ++s) {
        auto it = defined_.find(material_names_[s]);
        if (it != defined_.end()) {
            local[s] = it->second;
        } else if (!missing_mtl_) {
            // With a library missing, its one warning already explains the default material.
            warn(material_names_[s].empty()
                     ? std::string(
                           "usemtl without a name, and no unnamed material (newmtl without a "
                           "name) in the material libraries: the default material is used")
                     : "material '" + material_names_[s] +
                           "' (usemtl) is defined by no material library; the default material is "
                           "used");
        }
    }
    return local;
}

// Ear clipping in object space: an affine map keeps which corners form ears, so the triangles
// are the same wherever the mesh is placed.
void ObjParser::triangulate(const std::vector<size_t>& slot_material) {
    std::vector<glm::dvec3> polygon;
    for (const Face& f : faces_) {
        const size_t material = f.material_slot < 0
                                    ? ObjFile::kNone
                                    : slot_material[static_cast<size_t>(f.material_slot)];
        polygon.clear();
        for (size_t k = 0; k < f.count; ++k)
            polygon.push_back(obj_.positions[static_cast<size_t>(refs_[f.first_ref + k].v)]);
        for (const auto& tri : triangulate_polygon(polygon)) {
            ObjFile::Tri t;
            t.material = material;
            t.flat = f.flat;
            for (int c = 0; c < 3; ++c) {
                const FaceRef& r = refs_[f.first_ref + tri[static_cast<size_t>(c)]];
                t.v[c] = static_cast<size_t>(r.v);
                t.vn[c] = r.vn == kNone ? ObjFile::kNone : static_cast<size_t>(r.vn);
                t.vt[c] = r.vt == kNone ? ObjFile::kNone : static_cast<size_t>(r.vt);
            }
            obj_.triangles.push_back(t);
        }
    }
}

ObjFile ObjParser::parse() {
    const std::string content = text::read_file(path_, "OBJ file");
    reject_binary(path_, content);

    for (const text::Line& line : text::split_lines(content)) parse_line(line);

    // Forward references are legal OBJ; positive indices are checked against the final counts.
    const size_t nv = obj_.positions.size(), nvn = obj_.normals.size();
    for (const Face& f : faces_) {
        for (size_t k = 0; k < f.count; ++k) {
            const FaceRef& r = refs_[f.first_ref + k];
            if (r.v >= static_cast<long long>(nv))
                fail(f.line, "face vertex index " + std::to_string(r.v + 1) +
                                 " is out of range (the file has " + std::to_string(nv) +
                                 " vertices)");
            if (r.vn >= static_cast<long long>(nvn))
                fail(f.line, "face normal index " + std::to_string(r.vn + 1) +
                                 " is out of range (the file has " + std::to_string(nvn) +
                                 " normals)");
            if (r.vt >= static_cast<long long>(vt_count_))
                fail(f.line, "face texture index " + std::to_string(r.vt + 1) +
                                 " is out of range (the file has " + std::to_string(vt_count_) +
                                 " texture coordinates)");
        }
    }
    if (faces_.empty()) throw InputError(path_, "", "the OBJ holds no faces (nothing to render)");
    triangulate(resolve_materials());
    return std::move(obj_);
}

// Places one parsed file into the scene. The caller rolls the scene back if this throws.
size_t append(Scene& scene, const ObjFile& obj, const glm::dmat4& transform) {
    auto push_warning = [&](const std::string& w) {
        // The same OBJ may be instanced by several meshes: say each thing once.
        for (const std::string& old : scene.warnings)
            if (old == w) return;
        scene.warnings.push_back(w);
    };
    auto fail = [&](size_t line, const std::string& what) {
        throw InputError(obj.path, "line " + std::to_string(line), what);
    };

    const glm::dmat3 linear(transform);
    const double det = glm::determinant(linear);
    if (!std::isfinite(det) || std::abs(det) < 1e-300)
        throw InputError(obj.path, "", "the mesh transform is singular (a zero scale?)");
    const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
    const bool mirrored = det < 0.0;  // keep the winding consistent with the transformed normals

    if (scene.materials.empty()) scene.materials.push_back(Material{});
    const size_t material_base = scene.materials.size();
    scene.materials.insert(scene.materials.end(), obj.materials.begin(), obj.materials.end());
    for (const std::string& w : obj.warnings) push_warning(w);

    // World-space vertices and normals. Only what faces use is appended.
    std::vector<std::uint32_t> v_global(obj.positions.size(), Triangle::kNoNormal);
    std::vector<std::uint32_t> vn_global(obj.normals.size(), Triangle::kNoNormal);
    std::vector<char> vn_zero(obj.normals.size(), 0);
    constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
    auto vertex = [&](size_t i) {
        std::uint32_t& g = v_global[i];
        if (g == Triangle::kNoNormal) {
            const glm::dvec3 w = glm::dvec3(transform * glm::dvec4(obj.positions[i], 1.0));
            if (!(std::abs(w.x) <= kFloatMax && std::abs(w.y) <= kFloatMax &&
                  std::abs(w.z) <= kFloatMax))
                fail(obj.position_lines[i], "vertex is outside the float range once transformed");
            if (scene.positions.size() >= Triangle::kNoNormal)
                throw InputError(obj.path, "", "too many vertices in the scene");
            g = static_cast<std::uint32_t>(scene.positions.size());
            scene.positions.emplace_back(w);
            scene.bounds.extend(glm::vec3(w));
        }
        return g;
    };
    bool warned_zero_normal = false;
    auto normal = [&](size_t k) {
        if (vn_global[k] == Triangle::kNoNormal && !vn_zero[k]) {
            const glm::dvec3 w = normal_matrix * obj.normals[k];
            const double len = glm::length(w);
            if (!(len > 1e-30) || !std::isfinite(len)) {
                vn_zero[k] = 1;
                if (!warned_zero_normal)
                    push_warning(obj.path + ": line " + std::to_string(obj.normal_lines[k]) +
                                 ": zero-length normal: faces using it are shaded flat");
                warned_zero_normal = true;
            } else {
                if (scene.normals.size() >= Triangle::kNoNormal)
                    throw InputError(obj.path, "", "too many normals in the scene");
                vn_global[k] = static_cast<std::uint32_t>(scene.normals.size());
                scene.normals.emplace_back(glm::vec3(w / len));
            }
        }
        return vn_global[k];
    };

    std::vector<std::uint32_t> vt_global(obj.texcoords.size(), Triangle::kNoTexcoord);
    auto texcoord = [&](size_t k) {
        if (vt_global[k] == Triangle::kNoTexcoord) {
            vt_global[k] = static_cast<std::uint32_t>(scene.texcoords.size());
            scene.texcoords.emplace_back(glm::vec2(obj.texcoords[k]));
        }
        return vt_global[k];
    };

    size_t added = 0;
    for (const ObjFile::Tri& ot : obj.triangles) {
        Triangle t;
        t.material = ot.material == ObjFile::kNone
                         ? 0u
                         : static_cast<std::uint32_t>(material_base + ot.material);
        bool flat = ot.flat;
        for (int c = 0; c < 3; ++c) {
            t.vertex[c] = vertex(ot.v[c]);
            t.normal[c] = flat ? Triangle::kNoNormal : normal(ot.vn[c]);
            if (t.normal[c] == Triangle::kNoNormal) flat = true;
        }
        if (flat) t.normal[0] = t.normal[1] = t.normal[2] = Triangle::kNoNormal;
        const bool textured =
            ot.vt[0] != ObjFile::kNone && ot.vt[1] != ObjFile::kNone && ot.vt[2] != ObjFile::kNone;
        for (int c = 0; c < 3; ++c)
            t.texcoord[c] = textured ? texcoord(ot.vt[c]) : Triangle::kNoTexcoord;
        if (mirrored) {
            std::swap(t.vertex[1], t.vertex[2]);
            std::swap(t.normal[1], t.normal[2]);
            std::swap(t.texcoord[1], t.texcoord[2]);
        }
        scene.triangles.push_back(t);
        ++added;
    }
    if (added == 0)
        throw InputError(obj.path, "", "the OBJ holds no triangles (every face is degenerate)");
    ++scene.mesh_count;
    return added;
}

}  // namespace

ObjFile parse_obj(const std::string& obj_path, const MtlReader& read_mtl = {}) {
    return ObjParser(obj_path, read_mtl).parse();
}

size_t append_obj(Scene& scene, const ObjFile& obj, const glm::dmat4& transform) {
    // All or nothing: a failure leaves the scene as it was.
    const size_t materials = scene.materials.size(), positions = scene.positions.size(),
                 normals = scene.normals.size(), texcoords = scene.texcoords.size(),
                 triangles = scene.triangles.size(), warnings = scene.warnings.size();
    const Bounds bounds = scene.bounds;
    try {
        return append(scene, obj, transform);
    } catch (...) {
        scene.materials.resize(materials);
        scene.positions.resize(positions);
        scene.normals.resize(normals);
        scene.texcoords.resize(texcoords);
        scene.triangles.resize(triangles);
        scene.warnings.resize(warnings);
        scene.bounds = bounds;
        throw;
    }
}

}  // namespace legacy

namespace {

using testing_loaders::ScratchDir;

// Sets an environment variable for a scope.
class EnvVar {
public:
    EnvVar(const char* name, const std::string& value) : name_(name) {
        if (const char* old = std::getenv(name)) {
            had_ = true;
            old_ = old;
        }
        if (value.empty())
            ::unsetenv(name);
        else
            ::setenv(name, value.c_str(), 1);
    }
    ~EnvVar() {
        if (had_)
            ::setenv(name_, old_.c_str(), 1);
        else
            ::unsetenv(name_);
    }
    EnvVar(const EnvVar&) = delete;
    EnvVar& operator=(const EnvVar&) = delete;

private:
    const char* name_;
    bool had_ = false;
    std::string old_;
};

// How the new reader is run: chunk bytes ("" = its default) and threads.
struct Config {
    std::string chunk;
    int threads;
};
const std::vector<Config> kConfigs = {{"", 1}, {"", 2}, {"1", 2}, {"5", 3}, {"64", 2}, {"4096", 4}};

struct Outcome {
    bool ok = false;
    std::string error;
    ObjFile obj;
};

template <typename F>
Outcome outcome_of(F&& parse) {
    Outcome o;
    try {
        o.obj = parse();
        o.ok = true;
    } catch (const InputError& e) {
        o.error = e.what();
    }
    return o;
}

Outcome parse_with(const std::string& path, const Config& c) {
    EnvVar chunk("CLSHADE_LOAD_CHUNK_BYTES", c.chunk);
    EnvVar threads("CLSHADE_LOAD_THREADS", std::to_string(c.threads));
    return outcome_of([&] { return parse_obj(path); });
}

template <typename T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_material(const Material& a, const Material& b) {
    return a.name == b.name && same_bits(a.Ka, b.Ka) && same_bits(a.Kd, b.Kd) &&
           same_bits(a.Ks, b.Ks) && same_bits(a.Ke, b.Ke) && same_bits(a.Ns, b.Ns) &&
           same_bits(a.d, b.d) && a.illum == b.illum && a.map_Kd == b.map_Kd &&
           a.map_Ks == b.map_Ks && a.map_Ns == b.map_Ns && a.map_d == b.map_d &&
           a.map_bump == b.map_bump && a.map_Ka == b.map_Ka && a.map_norm == b.map_norm;
}

// "" when the two parses are the same bit for bit, else the first difference.
std::string difference(const ObjFile& a, const ObjFile& b) {
    if (a.path != b.path) return "path";
    if (a.positions.size() != b.positions.size())
        return "positions: " + std::to_string(a.positions.size()) + " vs " +
               std::to_string(b.positions.size());
    for (size_t i = 0; i < a.positions.size(); ++i)
        if (!same_bits(a.positions[i], b.positions[i])) return "position " + std::to_string(i);
    if (a.position_lines != b.position_lines) return "position lines";
    if (a.normals.size() != b.normals.size()) return "normal count";
    for (size_t i = 0; i < a.normals.size(); ++i)
        if (!same_bits(a.normals[i], b.normals[i])) return "normal " + std::to_string(i);
    if (a.normal_lines != b.normal_lines) return "normal lines";
    if (a.texcoords.size() != b.texcoords.size()) return "texcoord count";
    for (size_t i = 0; i < a.texcoords.size(); ++i)
        if (!same_bits(a.texcoords[i], b.texcoords[i])) return "texcoord " + std::to_string(i);
    if (a.triangles.size() != b.triangles.size())
        return "triangles: " + std::to_string(a.triangles.size()) + " vs " +
               std::to_string(b.triangles.size());
    for (size_t i = 0; i < a.triangles.size(); ++i) {
        const ObjFile::Tri &x = a.triangles[i], &y = b.triangles[i];
        for (int c = 0; c < 3; ++c)
            if (x.v[c] != y.v[c] || x.vn[c] != y.vn[c] || x.vt[c] != y.vt[c])
                return "triangle " + std::to_string(i) + " corners";
        if (x.material != y.material || x.flat != y.flat)
            return "triangle " + std::to_string(i) + " material/flat";
    }
    if (a.materials.size() != b.materials.size()) return "material count";
    for (size_t i = 0; i < a.materials.size(); ++i)
        if (!same_material(a.materials[i], b.materials[i])) return "material " + std::to_string(i);
    if (a.warnings != b.warnings) {
        std::string w = "warnings:";
        for (const std::string& s : a.warnings) w += "\n  a: " + s;
        for (const std::string& s : b.warnings) w += "\n  b: " + s;
        return w;
    }
    if (a.dependencies != b.dependencies) return "dependencies";
    return "";
}

std::string difference(const Scene& a, const Scene& b) {
    if (a.positions.size() != b.positions.size() ||
        !std::equal(a.positions.begin(), a.positions.end(), b.positions.begin(),
                    same_bits<glm::vec3>))
        return "positions";
    if (a.normals.size() != b.normals.size() ||
        !std::equal(a.normals.begin(), a.normals.end(), b.normals.begin(), same_bits<glm::vec3>))
        return "normals";
    if (a.texcoords.size() != b.texcoords.size() ||
        !std::equal(a.texcoords.begin(), a.texcoords.end(), b.texcoords.begin(),
                    same_bits<glm::vec2>))
        return "texcoords";
    if (a.triangles.size() != b.triangles.size() ||
        !std::equal(a.triangles.begin(), a.triangles.end(), b.triangles.begin(),
                    same_bits<Triangle>))
        return "triangles";
    if (a.materials.size() != b.materials.size() ||
        !std::equal(a.materials.begin(), a.materials.end(), b.materials.begin(), same_material))
        return "materials";
    if (!same_bits(a.bounds.min, b.bounds.min) || !same_bits(a.bounds.max, b.bounds.max) ||
        a.bounds.empty != b.bounds.empty)
        return "bounds";
    if (a.warnings != b.warnings) return "warnings";
    if (a.mesh_count != b.mesh_count) return "mesh count";
    return "";
}

// The new reader, in every configuration, against the legacy one: the same ObjFile or the same
// error message. Returns whether the legacy reader accepted the file.
bool expect_same_as_legacy(const std::string& path, const std::vector<Config>& configs = kConfigs,
                           const std::string& context = "") {
    const Outcome want = outcome_of([&] { return legacy::parse_obj(path); });
    for (const Config& c : configs) {
        const Outcome got = parse_with(path, c);
        const std::string where =
            "chunk '" + c.chunk + "', " + std::to_string(c.threads) + " threads" + context;
        EXPECT_EQ(got.ok, want.ok)
            << where << "\n  new: " << got.error << "\n  legacy: " << want.error;
        if (got.ok != want.ok) return want.ok;
        if (want.ok) {
            const std::string d = difference(want.obj, got.obj);
            EXPECT_EQ(d, "") << where;
            if (!d.empty()) return want.ok;
        } else {
            EXPECT_EQ(got.error, want.error) << where;
            if (got.error != want.error) return want.ok;
        }
    }
    return want.ok;
}

// ---- random valid OBJ text ----------------------------------------------------------------------

struct Shape {
    bool crlf = true, lone_cr = true;      // line endings besides \n
    bool continuations = true;             // `\` at the end of a line
    bool relative = true, forward = true;  // negative indices, indices to later `v`s
    bool polygons = true;
    bool extras = true;  // groups, comments, usemtl/mtllib, unknown statements
    bool bom = true;
    bool huge = true;  // numbers past the float range
};

std::string number_text(std::mt19937& rng, bool huge) {
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    char buf[64];
    switch (rng() % 24) {
        case 0:
            return "1e-5";
        case 1:
            return "+2.5";
        case 2:
            return "0x1.8p1";  // strtod reads hex
        case 3:
            return ".5";
        case 4:
            return "-7.";
        case 5:
            return "-0";
        case 6:
            return "4.9e-324";
        case 7:
            return huge ? "1.7976931348623157e308" : "-3.4e37";
        case 8:
            return "123456789012345678901234567890";
        case 9:
            return "0.1000000000000000055511151231257827";
        case 10:
            return "9007199254740993";  // 2^53 + 1: rounds
        case 11:
            return "0.30000000000000004440892098500626";
        case 12:
            return "-00012.5000";
        case 13:
            std::snprintf(buf, sizeof buf, "%.17g", u(rng));
            return buf;
        case 14:
            std::snprintf(buf, sizeof buf, "%.3e", u(rng));
            return buf;
        case 15:
            std::snprintf(buf, sizeof buf, "%d", static_cast<int>(rng() % 2000) - 1000);
            return buf;
        case 16:
            std::snprintf(buf, sizeof buf, "%.9f", u(rng) * 1e-9);
            return buf;
        default:
            std::snprintf(buf, sizeof buf, "%.6f", u(rng));
            return buf;
    }
}

std::string random_obj(std::mt19937& rng, size_t statements, const Shape& shape) {
    // Kinds first (so forward references know the final counts), then the text.
    enum Kind { kV, kVt, kVn, kF, kOther };
    std::vector<Kind> kinds = {kV, kV, kV, kVt, kVn};
    size_t total_v = 3, total_vt = 1, total_vn = 1;
    while (kinds.size() < statements) {
        const unsigned r = rng() % 20;
        const Kind k = r < 6    ? kV
                       : r < 8  ? kVt
                       : r < 10 ? kVn
                       : r < 17 ? kF
                                : (shape.extras ? kOther : kF);
        kinds.push_back(k);
        total_v += k == kV;
        total_vt += k == kVt;
        total_vn += k == kVn;
    }
    const char* separators[] = {" ", " ", " ", "\t", "  ", " \v", "\f "};
    auto sep = [&] { return std::string(separators[rng() % 7]); };
    auto ending = [&] {
        const unsigned r = rng() % 20;
        if (shape.crlf && r == 0) return std::string("\r\n");
        if (shape.lone_cr && r == 1) return std::string("\r");
        return std::string("\n");
    };
    auto index = [&](size_t so_far, size_t total) {
        if (shape.relative && so_far > 0 && rng() % 4 == 0)
            return "-" + std::to_string(1 + rng() % so_far);
        const size_t top = (shape.forward && rng() % 8 == 0) ? total : so_far;
        return std::to_string(1 + rng() % std::max<size_t>(top, 1));
    };
    const char* others[] = {"g group one",
                            "o thing",
                            "s 1",
                            "s off",
                            "# a comment",
                            "",
                            "   ",
                            "usemtl red",
                            "usemtl blue",
                            "usemtl nomat",
                            "usemtl ",
                            "usemtl my red paint",
                            "mtllib m.mtl",
                            "mtllib missing.mtl",
                            "l 1 2",
                            "vp 0.5 0.5",
                            "mg 1",
                            "curv2 1 2",
                            "usemtl red # trailing",
                            "p 1",
                            "maplib a b"};
    std::string s = shape.bom && rng() % 2 ? "\xEF\xBB\xBF" : "";
    size_t nv = 0, nvt = 0, nvn = 0;
    for (const Kind k : kinds) {
        std::vector<std::string> t;
        switch (k) {
            case kV: {
                t = {"v"};
                const unsigned n = rng() % 10 == 0 ? (rng() % 2 ? 4u : 6u) : 3u;
                for (unsigned i = 0; i < n; ++i) t.push_back(number_text(rng, shape.huge));
                ++nv;
                break;
            }
            case kVt: {
                t = {"vt"};
                for (unsigned i = 0, n = 1 + rng() % 3; i < n; ++i)
                    t.push_back(number_text(rng, shape.huge));
                ++nvt;
                break;
            }
            case kVn:
                t = {"vn", number_text(rng, shape.huge), number_text(rng, shape.huge),
                     number_text(rng, shape.huge)};
                ++nvn;
                break;
            case kF: {
                t = {rng() % 50 == 0 ? "fo" : "f"};
                const unsigned corners = shape.polygons && rng() % 4 == 0 ? 4 + rng() % 4 : 3;
                for (unsigned c = 0; c < corners; ++c) {
                    std::string v = index(nv, total_v);
                    switch (rng() % 4) {
                        case 0:
                            break;
                        case 1:
                            v += "/" + index(nvt, total_vt);
                            break;
                        case 2:
                            v += "//" + index(nvn, total_vn);
                            break;
                        default:
                            v += "/" + index(nvt, total_vt) + "/" + index(nvn, total_vn);
                            break;
                    }
                    t.push_back(v);
                }
                break;
            }
            case kOther:
                t = {others[rng() % (sizeof others / sizeof *others)]};
                break;
        }
        if (rng() % 30 == 0) t.push_back("# trailing comment");
        std::string line = rng() % 20 == 0 ? sep() : "";
        for (size_t i = 0; i < t.size(); ++i) {
            if (i > 0) {
                if (shape.continuations && rng() % 40 == 0)
                    line += (rng() % 2 ? " \\" : "\\") + ending();
                else
                    line += sep();
            }
            line += t[i];
        }
        if (rng() % 25 == 0) line += sep();
        s += line + ending();
    }
    if (rng() % 3 == 0 && !s.empty() && s.back() == '\n') s.pop_back();  // no final newline
    return s;
}

const char* kMtl =
    "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nnewmtl my red paint\nKd 0 1 0 # green\n";

// ---- tests
// ----------------------------------------------------------------------------------------

TEST(ObjChunked, RandomValidFilesMatchTheLegacyReaderInEveryConfiguration) {
    ScratchDir dir;
    dir.write("m.mtl", kMtl);
    std::mt19937 rng(9);
    int accepted = 0;
    for (int file = 0; file < 40; ++file) {
        Shape shape;
        shape.forward = file % 3 != 0;
        const std::string path = dir.write("r.obj", random_obj(rng, 40 + rng() % 400, shape));
        accepted += expect_same_as_legacy(path, kConfigs, ", file " + std::to_string(file));
        if (::testing::Test::HasFailure()) break;
    }
    EXPECT_GT(accepted,
              30);  // most are valid (a random polygon may still be degenerate: also fine)
}

TEST(ObjChunked, LargerFilesAcrossManyChunksAndWindows) {
    ScratchDir dir;
    dir.write("m.mtl", kMtl);
    std::mt19937 rng(91);
    for (int file = 0; file < 3; ++file) {
        const std::string path = dir.write("big.obj", random_obj(rng, 30000, Shape{}));
        EXPECT_TRUE(expect_same_as_legacy(path, {{"", 2}, {"200", 2}, {"3000", 3}, {"65536", 1}}));
    }
}

TEST(ObjChunked, MutatedFilesGiveTheSameResultOrTheSameError) {
    ScratchDir dir;
    dir.write("m.mtl", "newmtl red\nKd 1 0 0\nNs 10\n");
    dir.write("bad.mtl", "newmtl a\nKd 1 x 0\n");
    std::mt19937 rng(4321);
    const std::string seeds[] = {
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvt 0 0\n"
        "g a\nusemtl red\nf 1/1/1 2/1/1 3/1/1\nf -1 -2 -3 1\no b\nf 1 2 4 3\n",
        random_obj(rng, 120, Shape{}),
    };
    const char* pieces[] = {"f",           " ",
                            "/",           "//",
                            "-",           "0",
                            "1",           "99999999999",
                            "-2147483649", "nan",
                            "\n",          "\r",
                            "v",           "vn",
                            "vt",          "#",
                            "\\",          "usemtl",
                            "mtllib",      "\x00",
                            "\xff",        "1e308",
                            ".",           "-9",
                            "\x01",        "mtllib bad.mtl\n",
                            "9",           "+",
                            "1e999",       "\t"};
    const std::vector<Config> configs = {{"", 1}, {"1", 2}, {"3", 2}, {"17", 3}};
    int ok = 0, errors = 0;
    for (int iter = 0; iter < 1000 && !::testing::Test::HasFailure(); ++iter) {
        std::string text = seeds[iter % 2];
        const int edits = 1 + static_cast<int>(rng() % 6);
        for (int e = 0; e < edits; ++e) {
            const size_t at = rng() % (text.size() + 1);
            const std::string piece(pieces[rng() % (sizeof pieces / sizeof *pieces)]);
            const std::string p = piece.empty() ? std::string(1, '\0') : piece;
            if (rng() % 2)
                text.insert(at, p);
            else
                text.replace(at, std::min<size_t>(p.size(), text.size() - at), p);
        }
        const std::string path = dir.write("fuzz.obj", text);
        (expect_same_as_legacy(path, configs, ", iteration " + std::to_string(iter)) ? ok
                                                                                     : errors)++;
    }
    EXPECT_GT(ok, 50);
    EXPECT_GT(errors, 100);
}

TEST(ObjChunked, ErrorsAfterManyChunksKeepTheirLineAndPrecedence) {
    ScratchDir dir;
    dir.write("bad.mtl", "newmtl a\nKd 0.5 abc 0.2\n");
    std::string body;
    for (int i = 0; i < 2000; ++i) body += "v " + std::to_string(i) + " 1 2\n";
    for (int i = 1; i + 2 <= 2000; ++i)
        body += "f " + std::to_string(i) + "/" + "1 " + std::to_string(i + 1) + " " +
                std::to_string(i + 2) + "\n";
    const std::string start = "vt 0 0\n";
    const std::vector<std::string> files = {
        start + body + "f 1 2 x\n",                              // a malformed index, late
        start + body + "f 1 2 2001\n",                           // a forward reference past the end
        start + "f 1 2 5000\n" + body,                           // ... early, found by a re-read
        start + body + "f -1 -2 -2001\n",                        // relative, before the start
        start + body + "f 1 2 x\n" + body + "\x01",              // binary content wins, even after
        start + body + "mtllib bad.mtl\n" + body + "f 1 2 x\n",  // an MTL error before a later one
        start + body + "f 1/2 2 3\n",                            // vt past the end
        start + body + "f 1//1 2 3\n",                           // no vn at all
        start + "v 1 2\n" + body,                                // the very first line
        start + body + "f 1 2 3 \\\n 4 -99999\n",                // inside a continued line
    };
    for (size_t i = 0; i < files.size(); ++i) {
        const std::string path = dir.write("late.obj", files[i]);
        EXPECT_FALSE(expect_same_as_legacy(path, {{"", 2}, {"100", 2}, {"1000", 3}, {"7", 1}},
                                           ", file " + std::to_string(i)));
    }
}

TEST(ObjChunked, LineEndingsAndContinuationsAtEveryChunkBoundary) {
    ScratchDir dir;
    const std::string text = std::string("\xEF\xBB\xBF") +
                             "v 0 0 0\r\nv 1 0 0\rv 0 1 0\n\\\nv 1 1 \\\r\n0\r\r\n" +
                             "f 1 2 3\\\n\\\n\nf 2 4 3\r\nf 1 \\\r2 4\\";
    const std::string path = dir.write("endings.obj", text);
    std::vector<Config> configs;
    for (size_t chunk = 1; chunk <= text.size() + 1; ++chunk)
        configs.push_back({std::to_string(chunk), 2});
    EXPECT_TRUE(expect_same_as_legacy(path, configs));
}

TEST(ObjChunked, LinesLongerThanTheWindow) {
    ScratchDir dir;
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
    for (int i = 0; i < 3000; ++i) text += " " + std::to_string(1 + i % 3) + (i % 2 ? "" : "//");
    text += "\nf 1 2 3\n";
    const std::string path = dir.write("long.obj", text);
    EXPECT_FALSE(expect_same_as_legacy(path, {{"1", 2}, {"16", 2}, {"", 1}}));  // "1//": no vn
}

TEST(ObjChunked, AFifoIsReadWhole) {
    ScratchDir dir;
    std::mt19937 rng(5);
    Shape shape;
    shape.extras = false;
    const std::string text = random_obj(rng, 500, shape);
    const std::string fifo = dir.path("pipe.obj");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    std::thread writer([&] {
        std::ofstream out(fifo, std::ios::binary);
        out << text;
    });
    const Outcome got = parse_with(fifo, {"64", 2});
    writer.join();
    const Outcome want =
        outcome_of([&] { return legacy::parse_obj(dir.write("regular.obj", text)); });
    ASSERT_EQ(got.ok, want.ok) << got.error << want.error;
    if (want.ok) {
        ObjFile renamed = got.obj;
        renamed.path = want.obj.path;
        EXPECT_EQ(difference(want.obj, renamed), "");
    }
}

// load_obj_into (which places faces into the scene while it reads the file) against append_obj
// of the legacy reader's ObjFile, into a scene that already holds a mesh: the same Scene bit for
// bit, or the same error (and the scene left as it was).
void expect_same_scene(const ScratchDir& dir, const std::string& path, const glm::dmat4& m,
                       const std::vector<Config>& configs, const std::string& where) {
    const std::string first =
        dir.write("first.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\nl 1 2\n");
    Scene want;
    legacy::append_obj(want, legacy::parse_obj(first), glm::dmat4(1.0));
    const Scene before = want;
    std::string want_error;
    try {
        legacy::append_obj(want, legacy::parse_obj(path), m);
    } catch (const InputError& e) {
        want_error = e.what();
    }
    for (const Config& c : configs) {
        EnvVar chunk("CLSHADE_LOAD_CHUNK_BYTES", c.chunk);
        EnvVar threads("CLSHADE_LOAD_THREADS", std::to_string(c.threads));
        Scene got;
        legacy::append_obj(got, legacy::parse_obj(first), glm::dmat4(1.0));
        std::string got_error;
        try {
            load_obj_into(got, path, m);
        } catch (const InputError& e) {
            got_error = e.what();
        }
        const std::string config =
            where + ", chunk '" + c.chunk + "', " + std::to_string(c.threads) + " threads";
        EXPECT_EQ(got_error, want_error) << config;
        EXPECT_EQ(got_error.find("not found"), std::string::npos) << got_error;
        EXPECT_EQ(difference(want, got), "") << config;
        if (!want_error.empty()) {
            EXPECT_EQ(difference(before, got), "") << config;
        }
        // parse_obj + append_obj, the asset cache's way, too.
        Scene cached;
        legacy::append_obj(cached, legacy::parse_obj(first), glm::dmat4(1.0));
        std::string cached_error;
        try {
            append_obj(cached, parse_obj(path), m);
        } catch (const InputError& e) {
            cached_error = e.what();
        }
        EXPECT_EQ(cached_error, want_error) << config;
        EXPECT_EQ(difference(want, cached), "") << config;
    }
}

const std::vector<Config> kSceneConfigs = {{"", 1}, {"", 2}, {"9", 3}, {"300", 2}};

TEST(ObjChunked, LoadObjIntoIsParseThenAppendBitForBit) {
    ScratchDir dir;
    dir.write("m.mtl", kMtl);
    std::mt19937 rng(17);
    const glm::dmat4 transforms[] = {
        glm::dmat4(1.0),
        glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(1e3, -2, 0.5)),
                   glm::dvec3(1, -2, 0.25)),
        glm::rotate(glm::dmat4(1.0), 0.7, glm::dvec3(1, 2, 3)),
        glm::scale(glm::dmat4(1.0), glm::dvec3(1e36)),  // 1.7e308 vertices leave the float range
    };
    for (int file = 0; file < 16; ++file) {
        Shape shape;
        shape.forward = file % 2 == 0;  // forward references stop the streaming where they are
        shape.huge = file % 8 == 7;
        std::string text = random_obj(rng, 300 + 40 * file, shape);
        if (file % 4 == 0) text += "\nvn 0 0 0\nf 1//-1 2//-1 3//-1\n";  // a zero-length normal
        const std::string path = dir.write("s.obj", text);
        for (size_t t = 0; t < 4; ++t)
            expect_same_scene(dir, path, transforms[t], kSceneConfigs,
                              "file " + std::to_string(file) + ", transform " + std::to_string(t));
    }
}

TEST(ObjChunked, PlacingErrorsComeAfterTheFilesOwn) {
    ScratchDir dir;
    std::string body;
    for (int i = 0; i < 300; ++i) body += "v " + std::to_string(i) + " 1 2\nvn 0 1 0\n";
    for (int i = 1; i + 2 <= 300; ++i)
        body += "f " + std::to_string(i) + "//" + std::to_string(i) + " " + std::to_string(i + 1) +
                " " + std::to_string(i + 2) + "//1\n";
    const std::string huge = "v 1e300 0 0\nf -1 1 2\n";  // leaves the float range scaled by 1e10
    const glm::dmat4 scale = glm::scale(glm::dmat4(1.0), glm::dvec3(1e10));
    const std::vector<std::pair<std::string, glm::dmat4>> cases = {
        {body + huge + body, scale},                    // placing fails
        {body + huge + body + "f 1 2 x\n", scale},      // ... but a later malformed line wins
        {body + huge + body + "f 1 2 99999\n", scale},  // ... and so does a face past the end
        {body + "f 1 2 99999\n" + huge, scale},
        {body + "vn 0 0 0\nf 1//-1 2//-1 3//-1\n" + body,
         glm::dmat4(1.0)},                                                 // one warning, in order
        {body, glm::scale(glm::dmat4(1.0), glm::dvec3(1, 0, 1))},          // singular
        {body + "f 1 2 x\n", glm::scale(glm::dmat4(1.0), glm::dvec3(0))},  // ... but the file first
        {"v 1 2 3\nf 1 1 1\n", glm::dmat4(1.0)},  // degenerate only: no triangles
    };
    for (size_t i = 0; i < cases.size(); ++i) {
        const std::string path = dir.write("p.obj", cases[i].first);
        expect_same_scene(dir, path, cases[i].second, kSceneConfigs, "case " + std::to_string(i));
    }
}

// Real files: Debian's assimp-testmodels (tests/cli_assimp_models_test.cpp needs it too).
TEST(ObjChunked, AssimpTestModelsMatchTheLegacyReader) {
    const std::filesystem::path dir = "/usr/share/assimp/models/OBJ";
    if (!std::filesystem::exists(dir))
        GTEST_SKIP() << "assimp-testmodels is not installed (scripts/setup.sh)";
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".obj") continue;
        expect_same_as_legacy(entry.path().string(), {{"", 2}, {"64", 2}, {"1", 3}},
                              ", " + entry.path().string());
        ++files;
    }
    EXPECT_GT(files, 20);
}

// A sphere like the benchmark's (tests/support/meshes.h has no OBJ writer): v, vt, vn and
// `f a/b/c`, checked against an independent count and sampled values, on any thread count.
TEST(ObjChunked, SphereWithTexcoordsAndNormals) {
    ScratchDir dir;
    const int rings = 60, segments = 120;
    std::string text;
    std::vector<glm::dvec3> points;
    char buf[128];
    for (int r = 0; r <= rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const double th = 3.14159265358979 * r / rings,
                         ph = 2 * 3.14159265358979 * s / segments;
            points.emplace_back(std::sin(th) * std::cos(ph), std::cos(th),
                                std::sin(th) * std::sin(ph));
        }
    }
    for (const auto& p : points) {
        std::snprintf(buf, sizeof buf, "v %.6f %.6f %.6f\n", p.x, p.y, p.z);
        text += buf;
    }
    for (size_t i = 0; i < points.size(); ++i) text += "vt " + std::to_string(i % 7) + ".25 0.5\n";
    for (const auto& p : points) {
        std::snprintf(buf, sizeof buf, "vn %.6f %.6f %.6f\n", p.x, p.y, p.z);
        text += buf;
    }
    size_t faces = 0;
    auto id = [&](int r, int s) { return std::to_string(1 + r * segments + s % segments); };
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const std::string a = id(r, s), b = id(r, s + 1), c = id(r + 1, s),
                              d = id(r + 1, s + 1);
            text += "f " + a + "/" + a + "/" + a + " " + b + "/" + b + "/" + b + " " + d + "/" + d +
                    "/" + d + "\n";
            text += "f " + a + "/" + a + "/" + a + " " + d + "/" + d + "/" + d + " " + c + "/" + c +
                    "/" + c + "\n";
            faces += 2;
        }
    }
    const std::string path = dir.write("sphere.obj", text);
    EXPECT_TRUE(expect_same_as_legacy(path, {{"", 1}, {"", 2}, {"10000", 4}}));
    const Outcome o = parse_with(path, {"4096", 2});
    ASSERT_TRUE(o.ok) << o.error;
    ASSERT_EQ(o.obj.positions.size(), points.size());
    ASSERT_EQ(o.obj.triangles.size(), faces);
    for (size_t i = 0; i < points.size(); i += 97) {
        std::snprintf(buf, sizeof buf, "%.6f", points[i].y);
        EXPECT_EQ(o.obj.positions[i].y, std::strtod(buf, nullptr)) << i;
        EXPECT_EQ(o.obj.position_lines[i], i + 1);
        EXPECT_EQ(o.obj.normal_lines[i], 2 * points.size() + i + 1);
    }
    const ObjFile::Tri& last = o.obj.triangles.back();
    EXPECT_EQ(last.v[0], static_cast<size_t>(rings * segments - 1));  // a, d, c of the last quad
    EXPECT_EQ(last.v[1], static_cast<size_t>(rings * segments));
    EXPECT_EQ(last.v[2], static_cast<size_t>(rings * segments + segments - 1));
    EXPECT_FALSE(last.flat);
    EXPECT_EQ(last.vn[0], last.v[0]);
    Scene one, many;
    {
        EnvVar threads("CLSHADE_LOAD_THREADS", "1");
        load_obj_into(one, path, glm::dmat4(1.0));
    }
    {
        EnvVar threads("CLSHADE_LOAD_THREADS", "4");
        EnvVar chunk("CLSHADE_LOAD_CHUNK_BYTES", "3000");
        load_obj_into(many, path, glm::dmat4(1.0));
    }
    EXPECT_EQ(difference(one, many), "");
    EXPECT_EQ(one.triangles.size(), faces);
    expect_same_scene(dir, path, glm::dmat4(1.0), {{"", 2}, {"20000", 2}}, "sphere");
}

}  // namespace
}  // namespace clshade
