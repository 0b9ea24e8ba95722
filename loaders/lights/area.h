// clshade — area light (SPEC §3.4): a uniformly emitting rectangle or convex polygon, one- or
// two-sided. Diffuse is Lambert's closed form over the polygon clipped to P's horizon; specular
// is a linearly transformed cosine ("ltc", kernels/ltc_table.h) or a stratified estimator over
// `samples` points of the light ("sampled"); the reference also integrates it exactly (SPEC §6,
// approximations.area). docs/area_lights.md. Interface: loaders/lights/light.h.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

namespace clshade {

class JsonReader;
struct Scene;
struct LightBounds;
struct LightLoadContext;
struct PackedLights;
namespace reference {
struct SurfacePoint;
struct Shading;
}  // namespace reference

struct AreaLight {
    static constexpr const char* kType = "area";
    static constexpr int kMaxVertices = 16;
    static constexpr int kMaxSamples = 4096;
    bool rectangle = true;            // "shape": "rectangle" or "polygon"
    std::vector<glm::vec3> vertices;  // world space, counter-clockwise seen from the emitting
                                      // side; a rectangle's are c−u−v, c+u−v, c+u+v, c−u+v
    glm::vec3 normal{0, -1, 0};       // unit normal of the emitting side
    glm::vec3 radiance{0.0f};         // L_e (RGB)
    bool two_sided = false;
    bool visible = true;         // the emitting side is seen by the camera (SPEC §3.4)
    std::string method = "ltc";  // "ltc", "sampled"; "exact" only in validate's exact scene
    int samples = 16;            // "sampled": the stratified estimator's budget

    // {"type": "area", "shape": "rectangle", "position", "u", "v", "radiance", "two_sided"? false,
    //  "visible"? true, "method"? "ltc", "samples"? 16, "shadows"? false}, or "shape": "polygon"
    // with "vertices" (3 to 16, convex, planar within 1e-4 × the diameter) instead of
    // position/u/v.
    static AreaLight read(const JsonReader& r, const nlohmann::json& j, const std::string& at);
    void load_assets(const LightLoadContext&) {}
    bool approximated() const { return method != "exact"; }
    double area() const;  // of the float vertices, in double
    LightBounds bounds() const;
    void pack(PackedLights& out) const;
    double kernel_flops() const;  // host/gpu/: per lane, one evaluation
    glm::dvec3 reference_contribution(const reference::SurfacePoint& s,
                                      const reference::Shading& sh) const;
};

// SPEC §3.4 `visible`: appends every visible area light's emitting side to the scene's triangles
// (after the meshes', so the meshes' primids stay as they were): a fan with a material of Ke = L_e
// and Ka = Kd = Ks = 0, so that it shows L_e and hides what lies behind. A one-sided light also
// gets a black back: the same fan facing the other way, and the two are moved 1e-4 × the light's
// diameter apart along n, so that the side the camera sees is the nearer one.
void add_area_light_emitters(Scene& scene);

}  // namespace clshade
