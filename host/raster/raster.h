// clshade — the software rasterizer: scene + camera -> visibility buffer (loaders/visibility.h).
//
// How it works (host/raster.cpp):
//   1. every vertex goes to homogeneous pixel space (hx, hy, w): pixel = (hx / w, hy / w), w the
//      view depth along CameraFrame::forward, so pixel centres are exactly the SPEC §1 rays;
//   2. triangles crossing the near plane (w = near, a tiny fraction of the scene's extent) or the
//      guard band (2^15 pixels around the image centre) are clipped in that space, everything
//      behind the eye is culled; vertices snap to 1/4096 pixel (kSubpixelBits);
//   3. a triangle whose bounding box holds no pixel centre is dropped before any other work; one
//      whose box holds at most 2x2 centres (the common case in dense meshes) is resolved at once
//      into per-pixel fragments, in the setup loop itself; larger ones are binned to 32x32 tiles.
//      Setup takes triangles in chunks handed out to std::threads; the per-vertex arrays and the
//      tile bins are kept by the calling thread from one call to the next (thread_local), so a
//      repeated call reuses their memory instead of page-faulting in fresh buffers;
//      then the tiles are shaded by std::threads, with 64-bit
//      incremental edge functions and the top-left fill rule, so a shared edge or vertex is
//      covered exactly once;
//   4. depth is the exact 1/w plane of each triangle, evaluated in double at each pixel centre;
//      nearest wins, an exact tie goes to the lower triangle index. The result does not depend
//      on the thread count or on the order triangles are processed in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "loaders/camera.h"
#include "loaders/visibility.h"

namespace clshade {

// Snapped vertex precision: 1/4096 pixel. Finer than the float world positions resolve at
// usual distances, so even sub-pixel triangles of million-triangle meshes keep their shape.
constexpr int kSubpixelBits = 12;
constexpr int kRasterTileSize = 32;

// Where the time went in one call (for benchmarks and tuning).
struct RasterStats {
    double transform_ms = 0;         // vertices to pixel space, outcodes, snapping
    double setup_ms = 0;             // triangle setup, clipping, binning
    double raster_ms = 0;            // tiles
    std::size_t fragments = 0;       // pixels emitted directly by tiny triangles
    std::size_t tile_triangles = 0;  // (triangle, tile) pairs rasterized by the tile loop
};

class CoverageTest;  // host/raster/coverage.h

struct RasterOptions {
    int threads = 0;  // 0 = all hardware threads
    // Per-fragment coverage (alpha cut-outs); null: rasterize() uses an AlphaCutout for its frame
    // when the scene has a map_d (host/raster/coverage.h).
    const CoverageTest* coverage = nullptr;
};

// Software rasterizer (host/raster.cpp): perspective-correct, depth-tested, near-plane clipped,
// watertight (top-left fill rule on fixed-point edge functions), multi-threaded over tiles.
// Samples exactly the pixel centres (x+0.5, y+0.5) of the SPEC §1 camera.
VisibilityBuffer rasterize(const Scene& scene, const RasterOptions& options = {});

// Rasterizes `scene`'s triangles as seen by `frame` (its width/height give the buffer's size).
VisibilityBuffer rasterize(const Scene& scene, const CameraFrame& frame,
                           const RasterOptions& options = {}, RasterStats* stats = nullptr);

// The depth-only mode of the same rasterizer (shadow maps, SPEC §3.5): a square view of
// `resolution`² texels from `eye` along `forward`, texel (i, j) sampled at its centre. Perspective:
// texel = (x/z·scale + R/2, R/2 − y/z·scale) for view coordinates (x, y, z) along (right, up,
// forward), the near plane as rasterize()'s; orthographic: texel = (x·scale + R/2, R/2 − y·scale),
// z in [0, range]. The same snapping, fill rule and clipping as rasterize().
struct DepthView {
    bool orthographic = false;
    glm::dvec3 eye{0.0}, forward{0, 0, -1}, right{1, 0, 0}, up{0, 1, 0};
    double scale = 1.0;  // texels per unit of tangent (perspective) or of length (orthographic)
    double range = 1.0;  // orthographic: the depth extent [0, range]
    int resolution = 0;
};
constexpr float kDepthEmpty = 3.402823466e38f;  // FLT_MAX: a texel whose ray meets nothing

// Per texel, row-major: z (the view depth along forward) of the nearest surface on the texel
// centre's ray, from the triangle's exact depth plane, rounded to float; kDepthEmpty where none.
std::vector<float> rasterize_depth(const Scene& scene, const DepthView& view,
                                   const RasterOptions& options = {}, RasterStats* stats = nullptr);
// The same into `depth` (resolution² floats, any contents: every texel is written), so that the
// faces of a cube map go straight into its texel array.
void rasterize_depth_into(const Scene& scene, const DepthView& view, float* depth,
                          const RasterOptions& options = {}, RasterStats* stats = nullptr);

// Debug: for every pixel centre, how many triangles cover it (no depth test), row-major, with
// the same clipping, snapping and fill rule as rasterize(). A closed mesh wholly in front of the
// camera gives an even count at every pixel; a flat mesh without overlaps gives 0 or 1.
std::vector<std::uint32_t> coverage_count(const Scene& scene, const RasterOptions& options = {});
std::vector<std::uint32_t> coverage_count(const Scene& scene, const CameraFrame& frame,
                                          const RasterOptions& options = {});

// Tests: whether the vertex pass (perspective and orthographic) may take its AVX2 form where the
// CPU has AVX2 (the default); returns the previous setting. Both forms give the same bits.
bool use_avx2_vertex_pass(bool on);
// Whether the vertex pass would take its AVX2 form now (the CPU has AVX2 and it is allowed).
bool avx2_vertex_pass_active();

}  // namespace clshade
