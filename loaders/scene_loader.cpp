// clshade — scene files (SPEC §2) and bare OBJ files, loaded into a Scene.
//
// What a scene file must hold, and what it may leave out (SPEC §2 is silent on this; these are
// the choices, made to match what a pbrt or Blender user expects):
//   top level   "meshes" is required and holds at least one mesh. "camera", "lights", "ambient"
//               (default 0), "background" (default 0) and "specular" (default "blinn-phong") are
//               optional. Without "camera" the camera frames the meshes exactly as for a bare OBJ
//               (and a warning says so); without "lights" only ambient and Ke light the scene
//               (warned too).
//   camera      "position" and "look_at" are required; "up" defaults to [0, 1, 0], "fov_y_deg" to
//               40, "width" x "height" to 640 x 480. position must differ from look_at.
//   meshes[i]   "obj" is required; "translate" defaults to [0, 0, 0], "rotate_deg" to [0, 0, 0],
//               "scale" (a number or [x, y, z], none of them 0; negative mirrors) to 1.
//   lights[i]   "type" is required. point: "position", "intensity" required, "range" optional.
//               spot: "position", "direction", "intensity" required; "total_width_deg" defaults
//               to 30 and "falloff_start_deg" to 20; "range" optional. directional: "direction",
//               "radiance" required. environment: "image" required; "scale" 1, "rotation_deg" 0,
//               "resolution" [W, H] (integers >= 1; default: the image's own), "visible" false,
//               "method" "exact" (or "median-cut", with "median_cut_lights" 256); the image is
//               decoded and checked by loaders/environment.cpp after the file is read.
//   "light_culling" "clustered" (default) or "off"; "light_cutoff" E >= 0 (default 0 = off): every
//               point and spot light without "range" gets the range sqrt(max(I) / E) (SPEC §3.7);
//               a light with I = 0 keeps none (it contributes nothing anyway).
// Every key outside these is an error naming its path. Integers (width, height, resolution) may
// be written 640 or 640.0 but not 640.5. Paths resolve against the scene file's folder; the
// environment image must exist (decoding it is the image loader's job).
// Duplicate keys in one object are an error too (a JSON parser would silently keep the last).
#include "loaders/scene_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "common/files.h"
#include "common/text.h"
#include "loaders/asset_cache.h"
#include "loaders/environment.h"
#include "loaders/json_reader.h"
#include "loaders/obj_loader.h"
#include "loaders/text_lines.h"
#include "loaders/texture.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxImageSide = 16384;                                 // SPEC §2
constexpr long long kMaxImagePixels = 64LL * 1024 * 1024;            // SPEC §2: at most 64 Mpixels
constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t(256) << 20;  // a scene or manifest
constexpr int kDefaultWidth = 640, kDefaultHeight = 480;
constexpr float kDefaultFovY = 40.0f;

std::string fmt(double x) { return fmt_number(x); }
std::string fmt(const glm::vec3& v) {
    return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")";
}

using Reader = JsonReader;
const char* type_name(const json& j) { return json_type_name(j); }

// The DOM parser of json::parse behind a SAX handler that keeps the path to the value being read,
// so that a duplicate key is an error naming its path. (json::parse with a parser callback does
// the same but scans the whole parent array after every object it closes: quadratic, 10 s for
// 100 000 lights, 1000 s for a million.)
class PathTrackingSax {
public:
    PathTrackingSax(json& root, const std::string& file) : dom_(root, true), file_(file) {}

    bool null() { return element(), dom_.null(); }
    bool boolean(bool v) { return element(), dom_.boolean(v); }
    bool number_integer(json::number_integer_t v) { return element(), dom_.number_integer(v); }
    bool number_unsigned(json::number_unsigned_t v) { return element(), dom_.number_unsigned(v); }
    bool number_float(json::number_float_t v, const json::string_t& s) {
        return element(), dom_.number_float(v, s);
    }
    bool string(json::string_t& v) { return element(), dom_.string(v); }
    bool binary(json::binary_t& v) { return element(), dom_.binary(v); }
    bool start_object(std::size_t n) {
        element();
        stack_.emplace_back(false);
        return dom_.start_object(n);
    }
    bool key(json::string_t& k) {
        Frame& f = stack_.back();
        f.key = k;
        if (!f.keys.insert(k).second) throw InputError(file_, path(), "duplicate key");
        return dom_.key(k);
    }
    bool end_object() {
        stack_.pop_back();
        return dom_.end_object();
    }
    bool start_array(std::size_t n) {
        element();
        stack_.emplace_back(true);
        return dom_.start_array(n);
    }
    bool end_array() {
        stack_.pop_back();
        return dom_.end_array();
    }
    template <class Exception>
    bool parse_error(std::size_t position, const std::string& token, const Exception& ex) {
        return dom_.parse_error(position, token, ex);  // throws ex
    }

private:
    struct Frame {
        explicit Frame(bool is_array) : array(is_array) {}
        bool array;
        long long index = -1;
        std::string key;
        std::set<std::string> keys;
    };
    void element() {  // a value begins: in an array, it is the next element
        if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
    }
    std::string path() const {
        std::string p;
        for (const Frame& f : stack_) {
            if (f.array)
                p += "[" + std::to_string(f.index) + "]";
            else
                p = key_path(p, f.key);
        }
        return p;
    }
    nlohmann::detail::json_sax_dom_parser<json> dom_;
    const std::string& file_;
    std::vector<Frame> stack_;
};

// JSON parse with positions: a parse error names its line and column, and a duplicate key its path.
json parse_json(const std::string& path, const std::string& content) {
    auto place_of = [&](size_t offset) {  // 0-based byte offset -> "line L, column C"
        offset = std::min(offset, content.size());
        size_t line = 1, column = 1;
        for (size_t i = 0; i < offset; ++i) {
            if (content[i] == '\n') {
                ++line;
                column = 1;
            } else
                ++column;
        }
        return "line " + std::to_string(line) + ", column " + std::to_string(column);
    };
    // nlohmann's messages start "[json.exception.parse_error.101] parse error at line 1, column 5:
    // " and may quote raw input bytes: keep the description, printable.
    auto describe = [](const std::string& what) {
        std::string d = what;
        const size_t tag = d.find("] ");
        if (tag != std::string::npos) d = d.substr(tag + 2);
        const size_t at = d.find("parse error at line ");
        if (at != std::string::npos && d.find(": ", at) != std::string::npos)
            d = d.substr(d.find(": ", at) + 2);
        std::string out;
        for (unsigned char ch : d) {
            if (ch >= 0x20 && ch < 0x7F) {
                out += static_cast<char>(ch);
                continue;
            }
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02X", ch);
            out += hex;
        }
        return out;
    };
    try {
        json result;
        PathTrackingSax sax(result, path);
        json::sax_parse(content, &sax);
        return result;
    } catch (const json::parse_error& e) {
        // e.byte is the 1-based offset of the character that failed.
        throw InputError(path, place_of(e.byte == 0 ? 0 : e.byte - 1),
                         "not valid JSON: " + describe(e.what()));
    } catch (const json::exception& e) {
        // e.g. "number overflow parsing '1e999'": no offset is given, so find the literal.
        std::string place;
        const std::string what = e.what();
        const size_t q1 = what.find('\''),
                     q2 = q1 == std::string::npos ? q1 : what.find('\'', q1 + 1);
        if (q2 != std::string::npos && q2 > q1 + 1) {
            const size_t at = content.find(what.substr(q1 + 1, q2 - q1 - 1));
            if (at != std::string::npos) place = place_of(at);
        }
        throw InputError(path, place, "not valid JSON: " + describe(what));
    }
}

struct MeshSpec {
    std::string obj;  // resolved
    glm::dmat4 transform;
};

// SPEC §2: scale, then rotate about X, then Y, then Z (degrees), then translate.
glm::dmat4 mesh_transform(const glm::dvec3& translate, const glm::dvec3& rotate_deg,
                          const glm::dvec3& scale) {
    glm::dmat4 m(1.0);
    m = glm::translate(m, translate);
    m = glm::rotate(m, glm::radians(rotate_deg.z), glm::dvec3(0, 0, 1));
    m = glm::rotate(m, glm::radians(rotate_deg.y), glm::dvec3(0, 1, 0));
    m = glm::rotate(m, glm::radians(rotate_deg.x), glm::dvec3(1, 0, 0));
    m = glm::scale(m, scale);
    return m;
}

Camera read_camera(const Reader& r, const json& j) {
    const std::string at = "camera";
    r.expect_object(j, at);
    r.only_keys(j, at, {"position", "look_at", "up", "fov_y_deg", "width", "height"});
    Camera c;
    c.position = glm::vec3(r.vec3(r.required(j, at, "position"), "camera.position"));
    c.look_at = glm::vec3(r.vec3(r.required(j, at, "look_at"), "camera.look_at"));
    if (c.position == c.look_at) r.fail("camera.look_at", "must differ from camera.position");
    c.up = glm::vec3(0, 1, 0);
    if (const json* up = Reader::optional(j, "up")) c.up = glm::vec3(r.direction(*up, "camera.up"));
    c.fov_y_deg = kDefaultFovY;
    if (const json* fov = Reader::optional(j, "fov_y_deg")) {
        const double f = r.number(*fov, "camera.fov_y_deg");
        if (!(f > 0.0 && f < 180.0))
            r.fail("camera.fov_y_deg", "must be in (0, 180), got " + fmt(f));
        c.fov_y_deg = static_cast<float>(f);
    }
    c.width = kDefaultWidth;
    c.height = kDefaultHeight;
    if (const json* w = Reader::optional(j, "width"))
        c.width = r.integer(*w, "camera.width", 1, kMaxImageSide);
    if (const json* h = Reader::optional(j, "height"))
        c.height = r.integer(*h, "camera.height", 1, kMaxImageSide);
    return c;
}

MeshSpec read_mesh(const Reader& r, const json& j, const std::string& at) {
    r.expect_object(j, at);
    r.only_keys(j, at, {"obj", "translate", "rotate_deg", "scale"});
    MeshSpec m;
    m.obj = r.existing_file(r.required(j, at, "obj"), key_path(at, "obj"));
    glm::dvec3 translate(0.0), rotate(0.0), scale(1.0);
    if (const json* t = Reader::optional(j, "translate"))
        translate = r.vec3(*t, key_path(at, "translate"));
    if (const json* t = Reader::optional(j, "rotate_deg"))
        rotate = r.vec3(*t, key_path(at, "rotate_deg"));
    if (const json* s = Reader::optional(j, "scale")) {
        const std::string sp = key_path(at, "scale");
        if (s->is_number())
            scale = glm::dvec3(r.number(*s, sp));
        else if (s->is_array())
            scale = r.vec3(*s, sp);
        else
            r.fail(sp,
                   std::string("expected a number or an array of 3 numbers, got ") + type_name(*s));
        for (int i = 0; i < 3; ++i)
            if (scale[i] == 0.0)
                r.fail(sp, "a scale of 0 flattens the mesh (the transform must be invertible)");
    }
    m.transform = mesh_transform(translate, rotate, scale);
    return m;
}

// Applies --width/--height, then checks the pixel budget of SPEC §2.
void apply_size(const std::string& path, Camera& c, const SceneLoadOptions& opts) {
    auto side = [&](int v, const char* flag) {
        if (v < 0 || v > kMaxImageSide)
            throw InputError("", flag,
                             "must be from 1 to " + std::to_string(kMaxImageSide) + ", got " +
                                 std::to_string(v));
    };
    side(opts.width, "--width");
    side(opts.height, "--height");
    if (opts.width > 0) c.width = opts.width;
    if (opts.height > 0) c.height = opts.height;
    if (static_cast<long long>(c.width) * c.height > kMaxImagePixels) {
        const bool overridden = opts.width > 0 || opts.height > 0;
        throw InputError(overridden ? "" : path,
                         overridden ? "--width/--height" : "camera.width/height",
                         std::to_string(c.width) + " x " + std::to_string(c.height) +
                             " is more than 64 Mpixels (" + std::to_string(kMaxImagePixels) + ")");
    }
}

// The default light rig for a scene that names none of its own (a bare OBJ): a key point light
// up, right and in front of the mesh, scaled so the irradiance at the mesh centre is 1; a weaker
// fill directional light from the upper left; a little ambient.
void add_default_rig(Scene& s) {
    glm::dvec3 c(0.0);
    double radius = 1.0;
    if (!s.bounds.empty) {
        c = 0.5 * (glm::dvec3(s.bounds.min) + glm::dvec3(s.bounds.max));
        radius = 0.5 * glm::length(glm::dvec3(s.bounds.max) - glm::dvec3(s.bounds.min));
        if (!(radius > 0.0) || !std::isfinite(radius)) radius = 1.0;
    }
    const double key_distance = 3.0 * radius;
    PointLight key;
    key.position = glm::vec3(c + key_distance * glm::normalize(glm::dvec3(1.0, 1.2, 1.0)));
    key.intensity = glm::vec3(static_cast<float>(key_distance * key_distance));  // E = I / d^2 = 1
    DirectionalLight fill;
    fill.direction =
        glm::vec3(glm::normalize(glm::dvec3(1.0, -0.5, -1.0)));  // travels from upper left front
    fill.radiance = glm::vec3(0.25f);
    s.lights = {key, fill};
    s.ambient = glm::vec3(0.03f);
    s.warnings.push_back(s.path + ": default light rig: key point light at " + fmt(key.position) +
                         " with intensity " + fmt(key.intensity.x) +
                         ", fill directional light along " + fmt(fill.direction) +
                         " with radiance 0.25, ambient 0.03");
}

// Material names are bytes (SPEC is silent): a name that is not UTF-8 — 3ds Max writes Latin-1 —
// is read as Latin-1 so that JSON, reports and messages can show it, with one warning a scene.
// Faces were matched to materials by their bytes before this, so nothing else changes.
void readable_material_names(Scene& s) {
    std::string first;
    size_t converted = 0;
    for (Material& m : s.materials)
        if (!is_valid_utf8(m.name)) {
            m.name = latin1_to_utf8(m.name);
            if (converted++ == 0) first = m.name;
        }
    if (converted > 0)
        s.warnings.push_back(latin1_to_utf8(s.path) + ": " + std::to_string(converted) +
                             " material name" + (converted == 1 ? " is" : "s are") +
                             " not UTF-8 and " + (converted == 1 ? "was" : "were") +
                             " read as Latin-1 (first: \"" + first + "\")");
}

void warn_default_camera(Scene& s, const char* why) {
    const Camera& c = s.camera;
    s.warnings.push_back(s.path + ": " + why + ": default camera at " + fmt(c.position) +
                         " looking at " + fmt(c.look_at) + ", fov_y_deg " + fmt(c.fov_y_deg) +
                         ", " + std::to_string(c.width) + " x " + std::to_string(c.height));
}

// One mesh, through the cache when there is one (the same arithmetic either way: obj_loader.h).
void add_mesh(Scene& s, const std::string& obj, const glm::dmat4& transform, AssetCache* cache) {
    if (cache)
        append_obj(s, *cache->obj(obj), transform);
    else
        load_obj_into(s, obj, transform);
}

Scene load_bare_obj(const std::string& path, const SceneLoadOptions& opts, AssetCache* cache) {
    Scene s;
    s.path = path;
    Camera sized;
    sized.width = kDefaultWidth;
    sized.height = kDefaultHeight;
    apply_size(path, sized, opts);  // before the OBJ: a bad --width fails fast
    add_mesh(s, path, glm::dmat4(1.0), cache);
    readable_material_names(s);
    load_scene_textures(s, opts.strict, cache);
    s.camera = frame_bounds(s.bounds, sized.width, sized.height);
    warn_default_camera(s, "bare OBJ");
    add_default_rig(s);
    return s;
}

// SPEC §3.7: range = sqrt(max(I) / E) for every point and spot light without one. A range that
// does not fit a positive float (I = 0, or E so large that it underflows) leaves the light as it
// was; with I = 0 it contributes nothing either way, and an underflowing range is below 1e-38.
template <class T>
void cutoff_range(T& light, double cutoff) {
    if (light.range > 0) return;
    const double i =
        std::max({double(light.intensity.x), double(light.intensity.y), double(light.intensity.z)});
    const float range = static_cast<float>(std::sqrt(i / cutoff));
    if (range >= std::numeric_limits<float>::min() && std::isfinite(range)) light.range = range;
}

void apply_light_cutoff(std::vector<Light>& lights, double cutoff) {
    for (Light& l : lights) {
        if (auto* p = l.as<PointLight>()) cutoff_range(*p, cutoff);
        if (auto* sp = l.as<SpotLight>()) cutoff_range(*sp, cutoff);
    }
}

Scene load_json_scene(const std::string& path, const SceneLoadOptions& opts, AssetCache* cache) {
    const json doc = read_json_file(path, "scene file");
    const Reader r(path);
    if (!doc.is_object())
        r.fail("", std::string("a scene file holds a JSON object, got ") + type_name(doc));
    r.only_keys(doc, "",
                {"camera", "meshes", "ambient", "background", "specular", "lights", "light_culling",
                 "light_cutoff", "texture_filter"});

    Scene s;
    s.path = path;
    // Read and check everything in the file before loading any (possibly large) OBJ.
    const json* camera = Reader::optional(doc, "camera");
    if (camera) s.camera = read_camera(r, *camera);
    apply_size(path, s.camera, opts);

    const json& meshes = r.required(doc, "", "meshes");
    if (!meshes.is_array())
        r.fail("meshes", std::string("expected an array of meshes, got ") + type_name(meshes));
    if (meshes.empty()) r.fail("meshes", "a scene needs at least one mesh");
    std::vector<MeshSpec> specs;
    for (size_t i = 0; i < meshes.size(); ++i)
        specs.push_back(read_mesh(r, meshes[i], index_path("meshes", i)));

    if (const json* a = Reader::optional(doc, "ambient"))
        s.ambient = glm::vec3(r.colour(*a, "ambient"));
    if (const json* b = Reader::optional(doc, "background"))
        s.background = glm::vec3(r.colour(*b, "background"));
    if (const json* sp = Reader::optional(doc, "specular")) {
        const std::string m = r.string(*sp, "specular");
        if (m == "blinn-phong")
            s.specular = SpecularModel::BlinnPhong;
        else if (m == "phong")
            s.specular = SpecularModel::Phong;
        else
            r.fail("specular", "expected \"blinn-phong\" or \"phong\", got \"" + m + "\"");
    }
    if (const json* tf = Reader::optional(doc, "texture_filter")) {
        const std::string m = r.string(*tf, "texture_filter");
        if (m == "trilinear")
            s.texture_filter = TextureFilter::Trilinear;
        else if (m == "anisotropic")
            s.texture_filter = TextureFilter::Anisotropic;
        else
            r.fail("texture_filter",
                   "expected \"trilinear\" or \"anisotropic\", got \"" + m + "\"");
    }
    if (const json* lights = Reader::optional(doc, "lights")) {
        if (!lights->is_array())
            r.fail("lights", std::string("expected an array of lights, got ") + type_name(*lights));
        for (size_t i = 0; i < lights->size(); ++i)
            s.lights.push_back(read_light(r, (*lights)[i], index_path("lights", i)));
    }

    if (const json* c = Reader::optional(doc, "light_culling")) {
        const std::string m = r.string(*c, "light_culling");
        if (m == "clustered")
            s.light_culling = LightCulling::Clustered;
        else if (m == "off")
            s.light_culling = LightCulling::Off;
        else
            r.fail("light_culling", "expected \"clustered\" or \"off\", got \"" + m + "\"");
    }
    if (const json* c = Reader::optional(doc, "light_cutoff")) {
        const double e = r.number(*c, "light_cutoff");
        if (!(e >= 0.0)) r.fail("light_cutoff", "must be >= 0, got " + fmt_number(e));
        s.light_cutoff = e;
        if (e > 0.0) apply_light_cutoff(s.lights, e);
    }

    for (size_t i = 0; i < s.lights.size(); ++i) {
        const std::string place = index_path("lights", i);
        const LightLoadContext ctx{path, place, s.warnings, cache};
        std::visit([&](auto& l) { l.load_assets(ctx); }, s.lights[i].params);
    }

    for (const MeshSpec& m : specs) add_mesh(s, m.obj, m.transform, cache);
    readable_material_names(s);
    load_scene_textures(s, opts.strict, cache);
    add_area_light_emitters(s);  // after the meshes: their triangle indices stay as they were

    if (!camera) {
        s.camera = frame_bounds(s.bounds, s.camera.width, s.camera.height);
        warn_default_camera(s, "no \"camera\" in the scene");
    }
    if (s.lights.empty())
        s.warnings.push_back(path + ": no lights: only ambient and emission (Ke) light the scene");
    return s;
}

}  // namespace

Camera frame_bounds(const Bounds& bounds, int width, int height) {
    Camera c;
    c.width = width;
    c.height = height;
    c.fov_y_deg = kDefaultFovY;
    c.up = glm::vec3(0, 1, 0);
    glm::dvec3 centre(0.0);
    double radius = 1.0;
    if (!bounds.empty) {
        centre = 0.5 * (glm::dvec3(bounds.min) + glm::dvec3(bounds.max));
        radius = 0.5 * glm::length(glm::dvec3(bounds.max) - glm::dvec3(bounds.min));
        if (!(radius > 0.0) || !std::isfinite(radius)) radius = 1.0;  // a single point: any size
    }
    const double half_y = glm::radians(static_cast<double>(kDefaultFovY)) * 0.5;
    const double half_x = std::atan(std::tan(half_y) * width / height);
    const double margin = 1.1;  // 10% of the half-angle's room around the bounding sphere
    const double distance = margin * radius / std::sin(std::min(half_x, half_y));
    const glm::dvec3 view_from = glm::normalize(glm::dvec3(0.0, 0.35, 1.0));
    c.look_at = glm::vec3(centre);
    c.position = glm::vec3(centre + distance * view_from);
    return c;
}

json read_json_file(const std::string& path, const char* kind) {
    // The parsed document takes about 8 bytes of memory a byte of JSON (docs/limits.md): a cap
    // keeps a runaway generator's file an error instead of an out-of-memory kill.
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxJsonBytes)
        throw InputError(path, "",
                         "the " + std::string(kind) + " is " + std::to_string(size >> 20) +
                             " MiB; clshade reads at most " + std::to_string(kMaxJsonBytes >> 20) +
                             " MiB of JSON (about 2 million lights)");
    return parse_json(path, text::read_file(path, kind));
}

Scene load_scene(const std::string& path, const SceneLoadOptions& opts, AssetCache* cache) {
    if (lower_extension(path) == ".obj") return load_bare_obj(path, opts, cache);
    return load_json_scene(path, opts, cache);
}

}  // namespace clshade
