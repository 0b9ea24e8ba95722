// clshade — test and benchmark scenes built in code (no OBJ loader involved).
//
// Every generator appends one closed (or, for the grid, flat) mesh with shared vertices and smooth
// vertex normals to a Scene, applying `transform` to positions and its inverse transpose to
// normals, just as the loaders flatten a mesh into world space. Faces use material 0, which
// ensure_default_material() creates. Generators that take a target triangle count get within a
// few percent of it, so benchmarks can ask for 10k / 100k / 1M triangles.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include <glm/glm.hpp>

#include "loaders/scene.h"

namespace clshade::meshes {

// materials[0] is the SPEC §3.1 default material; adds it when the scene has none.
void ensure_default_material(Scene& scene);

// A closed UV sphere of radius 1 at the origin (before `transform`): single pole vertices, about
// `target_triangles` triangles (at least 2 * 3 * 2 = 12). Convex: every quad is planar.
void add_uv_sphere(Scene& scene, int target_triangles,
                   const glm::mat4& transform = glm::mat4(1.0f));

// A closed icosphere (subdivided icosahedron, 20 * 4^subdivisions triangles) of radius 1.
void add_icosphere(Scene& scene, int subdivisions, const glm::mat4& transform = glm::mat4(1.0f));

// A closed torus around +Y: ring radius `major`, tube radius `minor`, about `target_triangles`.
void add_torus(Scene& scene, int target_triangles, float major = 1.0f, float minor = 0.35f,
               const glm::mat4& transform = glm::mat4(1.0f));

// The closed cube [-1, 1]^3: 8 shared vertices, 12 triangles (face normals as vertex normals
// would need 24 vertices; this one has none, so it shades with geometric normals).
void add_cube(Scene& scene, const glm::mat4& transform = glm::mat4(1.0f));

// A flat grid of nx * ny quads, two triangles each, with shared vertices: corner `origin`, edges
// `du` (nx cells along it) and `dv` (ny cells). `diagonal_flip` alternates the split diagonal.
void add_grid(Scene& scene, int nx, int ny, const glm::vec3& origin, const glm::vec3& du,
              const glm::vec3& dv, bool diagonal_flip = true);

// A grid of about `target_triangles` triangles over the square [-1, 1]^2 in the XZ plane, y = 0.
void add_grid_target(Scene& scene, int target_triangles,
                     const glm::mat4& transform = glm::mat4(1.0f));

// Recomputes Scene::bounds from all positions.
void update_bounds(Scene& scene);

// A quad with corners c[0..3] (counter-clockwise seen from its front) as two triangles of
// `material`, without vertex normals; `textured`: with texture coordinates (0, 0), (1, 0),
// (1, 1), (0, 1) at the corners.
void add_quad(Scene& scene, const std::array<glm::vec3, 4>& c, std::uint32_t material,
              bool textured);
// A material whose map_d (SPEC §3.6) cuts away the u < ½ half of what it covers: a 64 × 1 alpha
// map, 0 left of its middle and 1 right of it, with its MIP levels, appended to scene.textures;
// `d` the material's dissolve. Returns the material's index.
std::uint32_t add_half_cut_material(Scene& scene, float d = 1.0f);

// Points the camera at the centre of the scene's bounding sphere from direction `from_dir`
// (camera offset, need not be unit), at the distance where the bounding sphere fills `fill` of
// the vertical field of view. Sets width, height and fov.
void frame_camera(Scene& scene, int width, int height, float fov_y_deg = 40.0f,
                  const glm::vec3& from_dir = glm::vec3(0.3f, 0.4f, 1.0f), float fill = 0.8f);

// A uniformly random rotation (quaternion from three uniforms, Shoemake).
glm::mat4 random_rotation(std::mt19937& rng);

// The standard benchmark scene: a UV sphere of about `target_triangles` framed at width x height.
Scene make_sphere_scene(int target_triangles, int width, int height);

}  // namespace clshade::meshes
