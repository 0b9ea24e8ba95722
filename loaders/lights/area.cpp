#include "loaders/lights/area.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "common/math.h"
#include "loaders/json_reader.h"
#include "loaders/lights/light.h"
#include "loaders/scene.h"

namespace clshade {

namespace {

// Newell's normal of a closed polygon: its length is twice the area, its direction the side from
// which the vertices run counter-clockwise.
glm::dvec3 newell(const std::vector<glm::dvec3>& v) {
    glm::dvec3 n(0.0);
    for (size_t i = 0; i < v.size(); ++i) {
        const glm::dvec3 &a = v[i], &b = v[(i + 1) % v.size()];
        n += glm::cross(a, b);
    }
    return n;
}

// SPEC §3.4's rules for a polygon: planar within 1e-4 × its diameter, non-zero area, convex, no
// two consecutive edges parallel, winding once. Errors name the vertex.
void check_polygon(const JsonReader& r, const std::vector<glm::dvec3>& v, const std::string& at) {
    const size_t n = v.size();
    double diameter = 0;
    for (size_t i = 0; i < n; ++i)
        for (size_t k = i + 1; k < n; ++k) diameter = std::max(diameter, glm::length(v[i] - v[k]));
    const glm::dvec3 nn = newell(v);
    const double twice_area = glm::length(nn);
    if (!(diameter > 0) || !(twice_area > 1e-12 * diameter * diameter))
        r.fail(at, "the polygon has zero area (its vertices are collinear or coincide)");
    const glm::dvec3 normal = nn / twice_area;
    glm::dvec3 centroid(0.0);
    for (const glm::dvec3& p : v) centroid += p / double(n);
    const double tol = 1e-4 * diameter;
    size_t worst = 0;
    double worst_off = -1;
    for (size_t i = 0; i < n; ++i) {
        const double off = std::abs(glm::dot(v[i] - centroid, normal));
        if (off > worst_off) {
            worst = i;
            worst_off = off;
        }
    }
    if (worst_off > tol)
        r.fail(index_path(at, worst), "is " + fmt_number(worst_off) +
                                          " off the polygon's plane (planar within 1e-4 x its "
                                          "diameter = " +
                                          fmt_number(tol) + " is required)");
    double turning = 0;
    for (size_t i = 0; i < n; ++i) {
        const glm::dvec3 e0 = v[i] - v[(i + n - 1) % n], e1 = v[(i + 1) % n] - v[i];
        const double l0 = glm::length(e0), l1 = glm::length(e1);
        if (!(l0 > 1e-9 * diameter) || !(l1 > 1e-9 * diameter))
            r.fail(index_path(at, i), "repeats the previous or the next vertex");
        const double s = glm::dot(glm::cross(e0, e1), normal) / (l0 * l1);
        const double c = glm::dot(e0, e1) / (l0 * l1);
        if (std::abs(s) < 1e-6)
            r.fail(index_path(at, i),
                   "the two edges that meet here are parallel (drop the vertex, or move it)");
        if (s < 0) r.fail(index_path(at, i), "the polygon is not convex at this vertex");
        turning += std::atan2(s, c);
    }
    if (std::abs(turning - 2 * kPi) > 1e-6)
        r.fail(at, "the polygon winds around itself more than once (a star, not convex)");
}

}  // namespace

AreaLight AreaLight::read(const JsonReader& r, const nlohmann::json& j, const std::string& at) {
    AreaLight l;
    const std::string shape = r.string(r.required(j, at, "shape"), key_path(at, "shape"));
    if (shape == "rectangle") {
        r.only_keys(j, at,
                    {"type", "shape", "position", "u", "v", "radiance", "two_sided", "visible",
                     "method", "samples", "shadows"});
    } else if (shape == "polygon") {
        r.only_keys(j, at,
                    {"type", "shape", "vertices", "radiance", "two_sided", "visible", "method",
                     "samples", "shadows"});
    } else {
        r.fail(key_path(at, "shape"),
               "unknown area light shape \"" + shape + "\" (expected rectangle or polygon)");
    }
    l.rectangle = shape == "rectangle";
    std::vector<glm::dvec3> v;
    if (l.rectangle) {
        const glm::dvec3 c = r.vec3(r.required(j, at, "position"), key_path(at, "position"));
        const glm::dvec3 u = r.direction(r.required(j, at, "u"), key_path(at, "u"));
        const glm::dvec3 w = r.direction(r.required(j, at, "v"), key_path(at, "v"));
        const double s = glm::length(glm::cross(u, w)) / (glm::length(u) * glm::length(w));
        if (!(s > 1e-6)) r.fail(key_path(at, "v"), "is parallel to u (the rectangle is a line)");
        v = {c - u - w, c + u - w, c + u + w, c - u + w};
    } else {
        const std::string vp = key_path(at, "vertices");
        const nlohmann::json& vs = r.required(j, at, "vertices");
        if (!vs.is_array())
            r.fail(vp, std::string("must be an array of [x, y, z], got ") + json_type_name(vs));
        if (vs.size() < 3 || vs.size() > size_t(kMaxVertices))
            r.fail(vp, "a polygon needs 3 to 16 vertices, got " + std::to_string(vs.size()));
        for (size_t i = 0; i < vs.size(); ++i) v.push_back(r.vec3(vs[i], index_path(vp, i)));
        check_polygon(r, v, vp);
    }
    // Positions as every consumer sees them (float); the normal from them, in double.
    std::vector<glm::dvec3> vf;
    for (const glm::dvec3& p : v) {
        l.vertices.push_back(glm::vec3(p));
        vf.push_back(glm::dvec3(glm::vec3(p)));
    }
    const glm::dvec3 nn = newell(vf);
    if (!(glm::length(nn) > 0)) r.fail(at, "the light has zero area in single precision");
    l.normal = glm::vec3(glm::normalize(nn));
    l.radiance = glm::vec3(r.colour(r.required(j, at, "radiance"), key_path(at, "radiance")));
    if (const auto* g = JsonReader::optional(j, "two_sided"))
        l.two_sided = r.boolean(*g, key_path(at, "two_sided"));
    if (const auto* g = JsonReader::optional(j, "visible"))
        l.visible = r.boolean(*g, key_path(at, "visible"));
    if (const auto* g = JsonReader::optional(j, "method")) {
        l.method = r.string(*g, key_path(at, "method"));
        if (l.method != "ltc" && l.method != "sampled")
            r.fail(key_path(at, "method"),
                   "unknown area light method \"" + l.method + "\" (expected ltc or sampled)");
    }
    if (const auto* g = JsonReader::optional(j, "samples"))
        l.samples = r.integer(*g, key_path(at, "samples"), 1, kMaxSamples);
    if (const auto* g = JsonReader::optional(j, "shadows"))
        if (r.boolean(*g, key_path(at, "shadows")))
            r.fail(key_path(at, "shadows"),
                   "area lights cast no shadows yet (SPEC §3.5 shadows point, spot, directional "
                   "and median-cut environment lights)");
    return l;
}

double AreaLight::area() const {
    std::vector<glm::dvec3> v;
    for (const glm::vec3& p : vertices) v.push_back(glm::dvec3(p));
    return 0.5 * glm::length(newell(v));
}

// An area light reaches everywhere in front of it (and behind, when two-sided): no finite bound.
LightBounds AreaLight::bounds() const { return LightBounds{}; }

void add_area_light_emitters(Scene& scene) {
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const AreaLight* a = scene.lights[i].as<AreaLight>();
        if (!a || !a->visible) continue;
        double diameter = 0;
        for (const glm::vec3& p : a->vertices)
            for (const glm::vec3& q : a->vertices)
                diameter = std::max(diameter, double(glm::length(p - q)));
        const glm::dvec3 n(a->normal);
        const double offset = a->two_sided ? 0.0 : 0.5e-4 * diameter;
        auto add_side = [&](const glm::vec3& Ke, double shift, bool reversed, const char* side) {
            Material m;
            m.name = "(area light " + std::to_string(i) + (side[0] ? " " : "") + side + ")";
            m.Kd = glm::vec3(0.0f);
            m.Ke = Ke;
            const auto material = static_cast<std::uint32_t>(scene.materials.size());
            scene.materials.push_back(m);
            const auto first = static_cast<std::uint32_t>(scene.positions.size());
            for (const glm::vec3& p : a->vertices)
                scene.positions.push_back(glm::vec3(glm::dvec3(p) + n * shift));
            const auto count = static_cast<std::uint32_t>(a->vertices.size());
            for (std::uint32_t k = 1; k + 1 < count; ++k) {
                Triangle t;
                t.vertex[0] = first;
                t.vertex[1] = first + (reversed ? k + 1 : k);
                t.vertex[2] = first + (reversed ? k : k + 1);
                t.normal[0] = t.normal[1] = t.normal[2] = Triangle::kNoNormal;
                t.material = material;
                scene.triangles.push_back(t);
            }
        };
        add_side(a->radiance, offset, false, a->two_sided ? "" : "front");
        if (!a->two_sided) add_side(glm::vec3(0.0f), -offset, true, "back");
    }
}

}  // namespace clshade
