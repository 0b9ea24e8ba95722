// clshade — Wavefront OBJ meshes, flattened into the world-space Scene.
//
// Why the OBJ text is parsed here and not by tinyobjloader's LoadObj: the Debian build
// (2.0.0rc10) was checked against what SPEC §5 and the loader issue ask for and falls short in
// ways a pre-scan cannot patch without re-parsing every line anyway:
//   - `mtllib a.mtl b.mtl` loads only a.mtl (it stops at the first file that opens);
//   - `usemtl my red` looks up "my" (names end at the first space);
//   - indices go through atoi, so `f 99999999999 1 2` wraps to an arbitrary index (only a warning);
//   - quads are split along the shorter diagonal, wrong for a concave quad;
//   - errors carry no line number, and malformed numbers read as 0.
// So this file reads OBJ statements itself, strictly, with a line number on every error; MTL
// libraries go through mtl_loader.cpp (which uses tinyobjloader's texture-option parser) and
// polygons through triangulate.cpp.
#include "loaders/obj_loader.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "common/errors.h"
#include "loaders/mtl_loader.h"
#include "loaders/text_lines.h"
#include "loaders/triangulate.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;

constexpr long long kNone = -1;

struct FaceRef {
    long long v;   // 0-based, or a positive index still to check against the final count
    long long vn;  // 0-based, or kNone
    long long vt;  // 0-based, or kNone (checked, not used)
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
        if (!text::parse_double(tok, v)) fail(line, std::string(what) + ": '" + tok + "' is not a number");
        if (!std::isfinite(v)) fail(line, std::string(what) + ": " + tok + " is not finite (NaN or infinity)");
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

long long ObjParser::index(size_t line, const std::string& tok, size_t count, const char* what) const {
    long long i = 0;
    if (!text::parse_int(tok, i))
        fail(line, std::string("face ") + what + " index '" + tok + "' is not an integer");
    if (i == 0) fail(line, std::string("face ") + what + " index 0 (OBJ indices start at 1)");
    if (i < 0) {  // relative: -1 is the latest one defined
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
            parts.push_back(tok.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
            if (slash == std::string::npos) break;
            start = slash + 1;
        }
        if (parts.size() > 3) fail(line, "face vertex '" + tok + "' has more than 3 parts");
        FaceRef r{index(line, parts[0], obj_.positions.size(), "vertex"), kNone, kNone};
        if (parts.size() == 2 && parts[1].empty())
            fail(line, "face vertex '" + tok + "' has an empty texture index");
        if (parts.size() >= 2 && !parts[1].empty()) r.vt = index(line, parts[1], vt_count_, "texture");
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
        const std::string resolved = (fs::path(name).is_absolute() ? fs::path(name) : folder_ / name)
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
        if (c < 3 || c > 7) fail(n, "v: expected 3 to 7 numbers (x y z [w] or x y z r g b), got " + std::to_string(c));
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
        for (size_t i = 0; i < c; ++i) number(n, "vt", t[1 + i]);
        ++vt_count_;
    } else if (key == "f" || key == "fo") {
        parse_face(n, t);
    } else if (key == "usemtl") {
        const std::string name = text::rest_after_keyword(line.text);
        if (name.empty()) {
            warn(n, "usemtl without a name: the default material is used");
            current_slot_ = -1;
            return;
        }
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
            warn("material '" + material_names_[s] +
                 "' (usemtl) is defined by no material library; the default material is used");
        }
    }
    return local;
}

// Ear clipping in object space: an affine map keeps which corners form ears, so the triangles
// are the same wherever the mesh is placed.
void ObjParser::triangulate(const std::vector<size_t>& slot_material) {
    std::vector<glm::dvec3> polygon;
    for (const Face& f : faces_) {
        const size_t material = f.material_slot < 0 ? ObjFile::kNone : slot_material[static_cast<size_t>(f.material_slot)];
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
            }
            obj_.triangles.push_back(t);
        }
    }
}

ObjFile ObjParser::parse() {
    const std::string content = text::read_file(path_, "OBJ file");
    text::reject_binary(path_, content);

    for (const text::Line& line : text::split_lines(content)) parse_line(line);

    // Forward references are legal OBJ; positive indices are checked against the final counts.
    const size_t nv = obj_.positions.size(), nvn = obj_.normals.size();
    for (const Face& f : faces_) {
        for (size_t k = 0; k < f.count; ++k) {
            const FaceRef& r = refs_[f.first_ref + k];
            if (r.v >= static_cast<long long>(nv))
                fail(f.line, "face vertex index " + std::to_string(r.v + 1) + " is out of range (the file has " +
                                 std::to_string(nv) + " vertices)");
            if (r.vn >= static_cast<long long>(nvn))
                fail(f.line, "face normal index " + std::to_string(r.vn + 1) + " is out of range (the file has " +
                                 std::to_string(nvn) + " normals)");
            if (r.vt >= static_cast<long long>(vt_count_))
                fail(f.line, "face texture index " + std::to_string(r.vt + 1) + " is out of range (the file has " +
                                 std::to_string(vt_count_) + " texture coordinates)");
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
            if (!(std::abs(w.x) <= kFloatMax && std::abs(w.y) <= kFloatMax && std::abs(w.z) <= kFloatMax))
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

    size_t added = 0;
    for (const ObjFile::Tri& ot : obj.triangles) {
        Triangle t;
        t.material = ot.material == ObjFile::kNone ? 0u : static_cast<std::uint32_t>(material_base + ot.material);
        bool flat = ot.flat;
        for (int c = 0; c < 3; ++c) {
            t.vertex[c] = vertex(ot.v[c]);
            t.normal[c] = flat ? Triangle::kNoNormal : normal(ot.vn[c]);
            if (t.normal[c] == Triangle::kNoNormal) flat = true;
        }
        if (flat) t.normal[0] = t.normal[1] = t.normal[2] = Triangle::kNoNormal;
        if (mirrored) {
            std::swap(t.vertex[1], t.vertex[2]);
            std::swap(t.normal[1], t.normal[2]);
        }
        scene.triangles.push_back(t);
        ++added;
    }
    if (added == 0) throw InputError(obj.path, "", "the OBJ holds no triangles (every face is degenerate)");
    ++scene.mesh_count;
    return added;
}

}  // namespace

ObjFile parse_obj(const std::string& obj_path, const MtlReader& read_mtl) {
    return ObjParser(obj_path, read_mtl).parse();
}

size_t append_obj(Scene& scene, const ObjFile& obj, const glm::dmat4& transform) {
    // All or nothing: a failure leaves the scene as it was.
    const size_t materials = scene.materials.size(), positions = scene.positions.size(),
                 normals = scene.normals.size(), triangles = scene.triangles.size(),
                 warnings = scene.warnings.size();
    const Bounds bounds = scene.bounds;
    try {
        return append(scene, obj, transform);
    } catch (...) {
        scene.materials.resize(materials);
        scene.positions.resize(positions);
        scene.normals.resize(normals);
        scene.triangles.resize(triangles);
        scene.warnings.resize(warnings);
        scene.bounds = bounds;
        throw;
    }
}

size_t load_obj_into(Scene& scene, const std::string& obj_path, const glm::dmat4& transform) {
    return append_obj(scene, parse_obj(obj_path), transform);
}

}  // namespace clshade
