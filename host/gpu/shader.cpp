#include "host/gpu/shader.h"

#include <algorithm>
#include <stdexcept>

#include "common/interrupt.h"
#include "common/parallel.h"
#include "common/timer.h"
#include "host/gpu/environment.h"
#include "host/gpu/gbuffer.h"
#include "host/raster/shadow_maps.h"

namespace clshade {

namespace {

constexpr size_t kDefaultBandPixels = size_t(1) << 18;

std::vector<std::string> program_files() {
    std::vector<std::string> files = common_kernel_files();
    files.push_back("resolve.cl");
    files.push_back("texture.cl");
    files.push_back("shade.cl");
    files.push_back("probe.cl");
    return files;
}

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

}  // namespace

std::vector<std::string> common_kernel_files() {
    std::vector<std::string> files = {"clshade_types.h", "simd.h", "brdf.h"};
    for (const std::string& f : light_kernel_files()) files.push_back(f);
    return files;
}

KernelShader::KernelShader(ClRuntime& runtime, ShaderLayout layout) : rt_(runtime) {
    // CPU (PoCL): 16 lanes a work-item, as AVX-512 holds 16 floats; GPUs vectorise across
    // work-items, so one lane each and a conventional work-group.
    lanes_ = layout.lanes ? layout.lanes : rt_.is_cpu() ? 16 : 1;
    local_ = layout.local ? layout.local : rt_.is_cpu() ? 8 : 64;
    if (lanes_ != 1 && lanes_ != 4 && lanes_ != 8 && lanes_ != 16)
        throw std::invalid_argument("KernelShader: lanes must be 1, 4, 8 or 16");
    // Doubles, where the device has them, for the decisions the model makes discontinuous
    // (kernels/simd.h, CLS_FP64); a device without them decides in float.
    const std::string ext = rt_.device().device.getInfo<CL_DEVICE_EXTENSIONS>();
    fp64_ = layout.fp64 && ext.find("cl_khr_fp64") != std::string::npos;
    band_pixels_ = layout.band_pixels ? layout.band_pixels : kDefaultBandPixels;
    fused_ = layout.fused;
    cull_min_records_ = layout.cull_min_records ? layout.cull_min_records : kDefaultCullMinRecords;
}

std::string KernelShader::build_options(SpecularModel model, bool flush_denormals) const {
    // -cl-denorms-are-zero: subnormal operands and results are flushed to zero. On PoCL's CPU
    // device this sets FTZ and DAZ in the worker threads' MXCSR for the kernel's run
    // (KernelDenormals.* checks that it does), so no instruction takes the subnormal microcode
    // assist of Intel cores; GPUs flush natively.
    std::string options = flush_denormals ? "-cl-denorms-are-zero " : "";
    options += "-DCLS_W=" + std::to_string(lanes_);
    if (model == SpecularModel::Phong) options += " -DCLS_SPECULAR_PHONG";
    if (fp64_) options += " -DCLS_FP64";
    return options;
}

cl::Program& KernelShader::program(SpecularModel model, bool flush_denormals) {
    return rt_.program(program_files(), build_options(model, flush_denormals));
}

KernelShader::Passes& KernelShader::passes(SpecularModel model) {
    Passes& p = passes_[model];
    if (!p.resolve) {
        try {
            cl::Program& prog = program(model);
            p.resolve = std::make_unique<ResolvePass>(prog);
            p.shade = std::make_unique<ShadePass>(prog, lanes_, local_);
            p.frame = std::make_unique<FramePass>(prog, lanes_, local_);
        } catch (const cl::Error& e) {
            throw ClError(std::string(e.what()) + " (creating the kernels)", e.err());
        }
    }
    return p;
}

void KernelShader::shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
                                 SpecularModel model, cl::Buffer& out) {
    passes(model).shade->run(rt_, gbuf, stride, lights, out);
}

void KernelShader::shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const PackedLights& lights,
                                 SpecularModel model, cl::Buffer& out) {
    shade_gbuffer(gbuf, stride, upload(lights), model, out);
}

void KernelShader::ensure_capacity(size_t points) {
    if (points <= capacity_) return;
    try {
        cl::Context& ctx = rt_.context();
        pixels_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, points * sizeof(cl_uint));
        prims_ = cl::Buffer(ctx, CL_MEM_READ_ONLY, points * sizeof(cl_uint));
        // Written whole by resolve: its points [count, stride) are the zeros that pad the
        // shade kernel's last work-items, so the host neither fills nor uploads anything.
        gbuf_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, CLS_PLANE_COUNT * points * sizeof(float));
        out_ = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, 3 * points * sizeof(float));
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (band buffers)", e.err());
    }
    capacity_ = points;
}

std::uint64_t KernelShader::cull_band(const DeviceLights& lights, size_t count, size_t stride) {
    // The band's P planes (the first three) where they are: mapped, on a CPU device the
    // buffer's own memory. The lists go straight into their mapped device buffers.
    static_assert(CLS_PLANE_PX == 0 && CLS_PLANE_PY == 1 && CLS_PLANE_PZ == 2, "P planes moved");
    cl::CommandQueue& q = rt_.queue();
    const auto* p = static_cast<const float*>(
        q.enqueueMapBuffer(gbuf_, CL_TRUE, CL_MAP_READ, 0, 3 * stride * sizeof(float)));
    const size_t items = stride / size_t(lanes_);
    std::uint64_t visits = 0;
    cl::Context& ctx = rt_.context();
    try {
        for (int t = 0; t < kLightTypeCount; ++t) {
            culling_.culled[t] = lights.grids[t] != nullptr;
            if (!culling_.culled[t]) continue;
            CulledLists& l = lists_[t];
            void* mapped = nullptr;
            const auto index_at = [&](size_t entries) {
                const size_t bytes = std::max<size_t>(entries, 1) * sizeof(cl_uint);
                if (bytes > index_capacity_[t]) {
                    const size_t grown = std::max(bytes, index_capacity_[t] * 3 / 2);
                    culling_.index[t] =
                        cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_ALLOC_HOST_PTR, grown);
                    index_capacity_[t] = grown;
                }
                mapped = q.enqueueMapBuffer(culling_.index[t], CL_TRUE,
                                            CL_MAP_WRITE_INVALIDATE_REGION, 0, bytes);
                return static_cast<std::uint32_t*>(mapped);
            };
            build_culled_lists(*lights.grids[t], p, p + stride, p + 2 * stride, count,
                               size_t(lanes_), items, l, 0, item_rows_.data(), index_at);
            if (mapped) q.enqueueUnmapMemObject(culling_.index[t], mapped);
            visits += l.visits;
            const size_t ranges_bytes = l.ranges.size() * sizeof(cl_uint);
            if (ranges_bytes > ranges_capacity_[t]) {
                culling_.ranges[t] = cl::Buffer(ctx, CL_MEM_READ_ONLY, ranges_bytes);
                ranges_capacity_[t] = ranges_bytes;
            }
            q.enqueueWriteBuffer(culling_.ranges[t], CL_TRUE, 0, ranges_bytes, l.ranges.data());
        }
    } catch (...) {
        q.enqueueUnmapMemObject(gbuf_, const_cast<float*>(p));
        throw;
    }
    q.enqueueUnmapMemObject(gbuf_, const_cast<float*>(p));
    return visits;
}

FrameStats KernelShader::shade_frame(const Scene& scene, const DeviceScene& device,
                                     const DeviceLights& lights, const VisibilityBuffer& vis,
                                     bool want_aov, ImageSink& sink) {
    // The program is built (or loaded from the binary cache) before the clock starts: its time
    // is the runtime's build_ms, reported apart from the frame's (render's "build").
    Passes& pass = passes(scene.specular);
    const Stopwatch total;
    FrameStats st;
    const int W = vis.width, H = vis.height;
    if (W <= 0 || H <= 0 || vis.prim.size() != size_t(W) * size_t(H))
        throw std::invalid_argument("KernelShader: malformed visibility buffer");
    const int rows = static_cast<int>(std::clamp<size_t>(band_pixels_ / size_t(W), 1, size_t(H)));
    // SPEC §3.7: culled lists when the scene asks for them and some light has a finite reach;
    // otherwise (and for "off") every point visits every record, as it always has.
    std::uint64_t records_culled_types = 0;  // what brute force visits a point
    for (int t = 0; t < kLightTypeCount; ++t)
        if (lights.grids[t]) records_culled_types += lights.grids[t]->size();
    st.culled = scene.light_culling == LightCulling::Clustered && lights.cullable() &&
                records_culled_types >= cull_min_records_;
    // With culling a row may gain up to lanes − 1 copies of its last point (below).
    const size_t lanes = size_t(lanes_);
    const size_t row_points = size_t(W) + (st.culled ? lanes - 1 : 0);
    const size_t band_capacity =
        std::max(round_up(size_t(rows) * row_points, padding()), padding());
    ensure_capacity(band_capacity);
    const ClsCamera camera = pack_camera(scene.camera, W, H);

    // The host's share of a band (compaction, background, scatter) runs on every core: while it
    // runs the device's threads are idle. Each thread takes a slice of rows; the covered points
    // of slice j start where those of slices < j end.
    const int threads = resolve_threads(0);
    std::vector<size_t> slice_start(size_t(threads) + 1);
    cl::CommandQueue& q = rt_.queue();
    // The frame kernel has no texture lookups yet: a scene with texture maps, or an --aov frame
    // of a scene with `vt` (the uv AOV), takes the G-buffer path (resolve, resolve_texture, shade).
    // A culled frame on the fused path runs the frame kernel twice: without lights, for the
    // points' P (its lists are built from them), then with its lists.
    const bool fused = fused_ && scene.textures.empty() && !(want_aov && !scene.texcoords.empty());
    ShadedImage band;
    const std::uint32_t* const frame_prim = vis.prim.data();
    const float background[3] = {scene.background[0], scene.background[1], scene.background[2]};
    for (int y0 = 0; y0 < H; y0 += rows) {
        throw_if_interrupted();  // SIGINT/SIGTERM: stop between bands (common/interrupt.h)
        Stopwatch clock;
        const int band_rows = std::min(rows, H - y0);
        const size_t first = size_t(y0) * W;
        const std::uint32_t* const prim = frame_prim + first;  // the band's visibility
        // Where the band's colours and coverage go: straight into the sink's frame when it keeps
        // one (no AOVs), else into `band`, handed to the sink at the end. Every pixel of the band
        // is written below (covered by the count, rgb by the colour or background pass), so
        // without AOV planes the band's buffers are reused as they are, not zeroed first; the
        // AOV planes need their zeros where nothing is hit.
        const BandSpan in_place = want_aov ? BandSpan{} : sink.band_in_place(y0, band_rows);
        if (!in_place.rgb) {
            if (want_aov) {
                band.allocate(W, band_rows, true);
            } else {
                band.width = W, band.height = band_rows;
                band.rgb.resize(size_t(W) * size_t(band_rows) * 3);
                band.covered.resize(size_t(W) * size_t(band_rows));
            }
        }
        float* const rgb = in_place.rgb ? in_place.rgb : band.rgb.data();
        unsigned char* const covered = in_place.rgb ? in_place.covered : band.covered.data();
        auto slice = [&](int t) {  // pixels [begin, end) of the band, whole rows
            const size_t r0 = size_t(band_rows) * size_t(t) / size_t(threads);
            const size_t r1 = size_t(band_rows) * size_t(t + 1) / size_t(threads);
            return std::pair<size_t, size_t>(r0 * W, r1 * W);
        };
        // With culling, each row's points fill whole work-items (copies of its last point pad
        // the last one; they shade to the same value and land on the same pixel), so that no
        // work-item's box spans two rows, from one side of the image to the other.
        const bool culled = st.culled;
        // The loops below copy what they use into locals first: captured by reference, every
        // pointer would be reloaded after each store (a byte store may alias anything).
        parallel_run(threads, [&](int t) {
            const std::uint32_t* const vp = prim;
            unsigned char* const cov = covered;
            size_t n = 0;
            const auto [begin, end] = slice(t);
            for (size_t r = begin; r < end; r += size_t(W)) {
                size_t in_row = 0;
                for (size_t p = r; p < r + size_t(W); ++p) {
                    const unsigned char hit = vp[p] != VisibilityBuffer::kMiss;
                    cov[p] = hit;
                    in_row += hit;
                }
                n += culled ? round_up(in_row, lanes) : in_row;
            }
            slice_start[size_t(t) + 1] = n;
        });
        for (int t = 0; t < threads; ++t) slice_start[size_t(t) + 1] += slice_start[size_t(t)];
        const size_t count = slice_start[size_t(threads)];
        const size_t stride = std::max(round_up(count, padding()), padding());
        st.host_ms += clock.ms();

        if (count > 0) {
            try {
                // Compact the covered pixels straight into the device's point lists (mapped:
                // on a CPU device the buffers' own memory, no copy).
                clock.restart();
                auto* pixel_ids = static_cast<cl_uint*>(q.enqueueMapBuffer(
                    pixels_, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, count * sizeof(cl_uint)));
                auto* prims = static_cast<cl_uint*>(q.enqueueMapBuffer(
                    prims_, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, count * sizeof(cl_uint)));
                st.transfer_ms += clock.ms();
                clock.restart();
                if (culled) item_rows_.assign(stride / lanes, ~0u);
                cl_uint* const item_rows = item_rows_.data();
                parallel_run(threads, [&](int t) {
                    const std::uint32_t* const vp = prim;
                    cl_uint* const ids = pixel_ids;
                    cl_uint* const ps = prims;
                    cl_uint* const rows_of = item_rows;
                    size_t i = slice_start[size_t(t)];
                    const size_t limit = slice_start[size_t(t) + 1];  // the next slice's first
                    const auto [begin, end] = slice(t);
                    for (size_t r = begin; r < end; r += size_t(W)) {
                        const size_t row_first = i;
                        for (size_t p = r; p < r + size_t(W); ++p) {
                            const std::uint32_t pr = vp[p];
                            // Without a branch on coverage: every pixel is written at i, kept by
                            // advancing i only where covered (a later point, or a row's padding,
                            // overwrites the others). Only past the slice's last point (i ==
                            // limit) would that write land in the next slice's first.
                            if (i < limit) {
                                ids[i] = static_cast<cl_uint>(first + p);
                                ps[i] = pr;
                            }
                            i += pr != VisibilityBuffer::kMiss;
                        }
                        if (!culled || i == row_first) continue;
                        for (; i % lanes != 0; ++i) {  // row_first is a multiple of lanes
                            ids[i] = ids[i - 1];
                            ps[i] = ps[i - 1];
                        }
                        for (size_t k = row_first; k < i; k += lanes)
                            rows_of[k / lanes] = cl_uint(y0 + int(r / size_t(W)));
                    }
                });
                st.host_ms += clock.ms();
                clock.restart();
                q.enqueueUnmapMemObject(pixels_, pixel_ids);
                q.enqueueUnmapMemObject(prims_, prims);
                st.transfer_ms += clock.ms();
                if (fused) {
                    if (st.culled) {
                        clock.restart();
                        pass.frame->run(rt_, device, camera, pixels_, prims_, count, nullptr,
                                        stride, out_, &gbuf_, 3);  // P: planes 0, 1, 2
                        st.resolve_ms += clock.ms();
                        clock.restart();
                        st.light_visits += cull_band(lights, count, stride);
                        st.cull_ms += clock.ms();
                    }
                    clock.restart();
                    pass.frame->run(rt_, device, camera, pixels_, prims_, count, &lights, stride,
                                    out_, want_aov ? &gbuf_ : nullptr, kAovPlaneCount,
                                    st.culled ? &culling_ : nullptr);
                    st.shade_ms += clock.ms();
                } else {
                    clock.restart();
                    pass.resolve->run(rt_, device, camera, pixels_, prims_, count, gbuf_, stride);
                    st.resolve_ms += clock.ms();
                    if (st.culled) {
                        clock.restart();
                        st.light_visits += cull_band(lights, count, stride);
                        st.cull_ms += clock.ms();
                    }
                    clock.restart();
                    pass.shade->run(rt_, gbuf_, stride, lights, out_,
                                    st.culled ? &culling_ : nullptr);
                    st.shade_ms += clock.ms();
                }
            } catch (const cl::Error& e) {
                throw ClError(std::string(e.what()) + " (frame band)", e.err());
            }
        }

        // Read the colours (and AOV planes) where they are, then background where nothing is
        // hit, the visible environments, and the covered pixels' values.
        const float* colours = nullptr;
        const float* aov_planes = nullptr;
        try {
            clock.restart();
            if (count > 0) {
                colours = static_cast<const float*>(
                    q.enqueueMapBuffer(out_, CL_TRUE, CL_MAP_READ, 0, 3 * stride * sizeof(float)));
                if (want_aov)  // the AOV planes are the first kAovPlaneCount
                    aov_planes = static_cast<const float*>(
                        q.enqueueMapBuffer(gbuf_, CL_TRUE, CL_MAP_READ, 0,
                                           size_t(kAovPlaneCount) * stride * sizeof(float)));
            }
            st.transfer_ms += clock.ms();
        } catch (const cl::Error& e) {
            throw ClError(std::string(e.what()) + " (frame band read-back)", e.err());
        }
        // One pass writes every pixel: its colour where covered, the background elsewhere; then
        // the visible environments over the background.
        clock.restart();
        parallel_run(threads, [&](int t) {
            size_t i = slice_start[size_t(t)];
            const auto [begin, end] = slice(t);
            const GBufferView g{aov_planes, stride};
            const float* const red = colours;
            const float* const green = colours ? colours + stride : nullptr;
            const float* const blue = colours ? colours + 2 * stride : nullptr;
            float* const out = rgb;
            const unsigned char* const cov = covered;
            const float bg0 = background[0], bg1 = background[1], bg2 = background[2];
            for (size_t r = begin; r < end; r += size_t(W)) {
                if (culled) i = round_up(i, lanes);  // row padding
                for (size_t p = r; p < r + size_t(W); ++p) {
                    float* const o = out + p * 3;
                    if (!cov[p]) {
                        o[0] = bg0, o[1] = bg1, o[2] = bg2;
                        continue;
                    }
                    o[0] = red[i], o[1] = green[i], o[2] = blue[i];
                    if (want_aov) {
                        for (int c = 0; c < 3; ++c) {
                            band.P[p * 3 + c] = g.at(CLS_PLANE_PX + c, i);
                            band.N[p * 3 + c] = g.at(CLS_PLANE_NX + c, i);
                            band.Ka[p * 3 + c] = g.at(CLS_PLANE_KAR + c, i);
                            band.Kd[p * 3 + c] = g.at(CLS_PLANE_KDR + c, i);
                            band.Ks[p * 3 + c] = g.at(CLS_PLANE_KSR + c, i);
                        }
                        band.Ns[p] = g.at(CLS_PLANE_NS, i);
                        band.uv[p * 2 + 0] = g.at(CLS_PLANE_U, i);
                        band.uv[p * 2 + 1] = g.at(CLS_PLANE_V, i);
                        band.primid[p] = static_cast<std::int32_t>(prim[p]);
                    }
                    ++i;
                }
            }
        });
        fill_environment_background(scene, W, band_rows, covered, rgb, y0);
        st.host_ms += clock.ms();
        try {
            clock.restart();
            if (colours) q.enqueueUnmapMemObject(out_, const_cast<float*>(colours));
            if (aov_planes) q.enqueueUnmapMemObject(gbuf_, const_cast<float*>(aov_planes));
            if (colours) q.finish();
            st.transfer_ms += clock.ms();
        } catch (const cl::Error& e) {
            throw ClError(std::string(e.what()) + " (frame band read-back)", e.err());
        }
        if (!in_place.rgb) {
            clock.restart();
            sink.write_band(y0, band);
            st.sink_ms += clock.ms();
        }
        size_t points = count;
        if (culled) {
            points = 0;
            for (size_t p = 0; p < size_t(band_rows) * W; ++p) points += covered[p];
        } else {
            st.light_visits += records_culled_types * count;
        }
        st.points += points;
        st.shaded += count;
        ++st.bands;
    }
    st.total_ms = total.ms();
    return st;
}

ShadedImage KernelShader::shade(const Scene& scene, const VisibilityBuffer& vis, bool want_aov) {
    const Stopwatch clock;
    DeviceScene device(rt_, scene);
    ImageAccumulator acc(vis.width, vis.height, want_aov);
    if (scene_has_shadows(scene)) {  // the frame's shadow maps, as FramePipeline does
        const ShadowMaps maps = build_shadow_maps(scene);
        const DeviceLights lights = upload_lights(rt_, pack_lights(scene, &maps));
        shade_frame(scene, device, lights, vis, want_aov, acc);
    } else {
        shade_frame(scene, device, device.lights, vis, want_aov, acc);
    }
    acc.image.shade_ms = clock.ms();
    return std::move(acc.image);
}

}  // namespace clshade
