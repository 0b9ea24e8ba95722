#include "host/app/pipeline.h"

#include <algorithm>

#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "common/timer.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "host/validate/approximations.h"
#include "host/validate/report.h"

namespace clshade {

namespace {

// Hands bands to `inner` on a thread of its own, so that encoding and writing band k (one core:
// EXR zip, PNG deflate) overlaps shading band k + 1 on the device. At most `depth` bands wait;
// bands reach `inner` in order. An error of `inner` is rethrown by the next write_band or by
// finish(); the destructor joins the thread without throwing.
class AsyncSink : public ImageSink {
public:
    explicit AsyncSink(ImageSink& inner, size_t depth = 2)
        : inner_(inner), depth_(depth), worker_([this] { run(); }) {}
    ~AsyncSink() override { stop(); }

    // The band is copied into a buffer the writer has finished with, where there is one (its
    // vectors keep their capacity: no new pages to fault in for every band), outside the lock.
    void write_band(int y0, const ShadedImage& band) override {
        Item item{y0, {}};
        {
            std::unique_lock<std::mutex> lock(mutex_);
            room_.wait(lock, [&] { return error_ || queue_.size() < depth_; });
            if (error_) std::rethrow_exception(error_);
            if (!spare_.empty()) {
                item.band = std::move(spare_.back());
                spare_.pop_back();
            }
        }
        item.band = band;
        std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back(std::move(item));
        ready_.notify_one();
    }
    // Waits until every band has reached `inner`; rethrows its error.
    void finish() {
        stop();
        if (error_) std::rethrow_exception(error_);
    }

private:
    struct Item {
        int y0;
        ShadedImage band;
    };
    void run() {
        for (;;) {
            Item item;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                ready_.wait(lock, [&] { return done_ || !queue_.empty(); });
                if (queue_.empty()) return;
                item = std::move(queue_.front());
                queue_.pop_front();
            }
            try {
                if (!error_) inner_.write_band(item.y0, item.band);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                error_ = std::current_exception();
            }
            {
                std::lock_guard<std::mutex> lock(mutex_);
                spare_.push_back(std::move(item.band));
            }
            room_.notify_one();
        }
    }
    void stop() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            done_ = true;
        }
        ready_.notify_all();
        if (worker_.joinable()) worker_.join();
    }

    ImageSink& inner_;
    size_t depth_;
    std::mutex mutex_;
    std::condition_variable ready_, room_;
    std::deque<Item> queue_;
    std::vector<ShadedImage> spare_;  // bands written, their buffers kept for the next ones
    bool done_ = false;
    std::exception_ptr error_;
    std::thread worker_;
};

}  // namespace

FramePipeline::FramePipeline(int device_index, ShaderLayout layout)
    : rt_(std::make_unique<ClRuntime>(device_index)),
      shader_(std::make_unique<KernelShader>(*rt_, layout)) {}

Rasterized FramePipeline::rasterize(const Scene& scene) {
    const Stopwatch clock;
    Rasterized r;
    r.vis = clshade::rasterize(scene);
    r.raster_ms = clock.ms();
    return r;
}

const DeviceScene& FramePipeline::device_scene(const Scene& scene, const void* key) {
    if (!key) key = &scene;
    if (!device_ || device_key_ != key) {
        device_.reset();  // the previous scene's buffers go before the next one's arrive
        device_ = std::make_unique<DeviceScene>(*rt_, scene);
        device_key_ = key;
        ++uploads_;
    }
    return *device_;
}

FrameLights FramePipeline::frame_lights(const Scene& scene, const DeviceScene& device) {
    FrameLights f;
    f.lights = &device.lights;
    if (!scene_has_shadows(scene)) return f;
    // The maps depend on the camera (a directional light's map is fitted to its view): built for
    // every frame, from the same rasterizer as the visibility buffer.
    f.maps = build_shadow_maps(scene, {}, &spare_maps_);
    f.shadowed = upload_lights(*rt_, pack_lights(scene, &f.maps), &spare_texels_);
    spare_texels_ = cl::Buffer();  // lent to this frame until recycle() hands it back
    f.lights = &f.shadowed;
    return f;
}

FrameStats FramePipeline::render(const Scene& scene, const VisibilityBuffer& vis,
                                 const std::string& output, const WriteOptions& options,
                                 const void* key) {
    const DeviceScene& device = device_scene(scene, key);
    FrameLights fl = frame_lights(scene, device);
    ImageFileWriter writer(output, vis.width, vis.height, options);
    FrameStats st;
    {
        AsyncSink async(writer);
        st = shader_->shade_frame(scene, device, *fl.lights, vis, options.aov, async);
        st.shadow_maps_ms = fl.maps.raster_ms;
        const Stopwatch clock;
        async.finish();
        st.sink_ms += clock.ms();  // what the writer still had to do after the last band
        st.total_ms += clock.ms();
    }
    recycle(std::move(fl));
    const Stopwatch clock;
    writer.commit();
    st.sink_ms += clock.ms();
    st.total_ms += clock.ms();
    return st;
}

Validation FramePipeline::validate(const Scene& scene, const VisibilityBuffer& vis,
                                   const ValidateSettings& settings, const void* key) {
    Validation v;
    const DeviceScene& device = device_scene(scene, key);
    FrameLights fl = frame_lights(scene, device);
    ImageAccumulator kernel(vis.width, vis.height, true);
    const FrameStats ks = shader_->shade_frame(scene, device, *fl.lights, vis, true, kernel);
    v.kernel = std::move(kernel.image);
    v.kernel.shade_ms = ks.shading_ms();

    // The reference looks the same maps up (docs/shadows.md), so pass/fail judges the kernel.
    reference::Shadowing with_maps;
    const bool shadows = !fl.maps.empty();
    if (shadows) {
        with_maps.mode = reference::Shadowing::Mode::Maps;
        with_maps.maps = &fl.maps;
    }
    Stopwatch clock;
    v.reference = reference::shade(scene, vis, 0, with_maps);
    const double reference_ms = clock.ms();
    v.metrics = compare_images(v.kernel, v.reference, settings.rel_tol);
    v.json = settings.context.is_object() ? settings.context : nlohmann::json::object();
    v.json.update(metrics_json(v.metrics));
    v.json["kernel_ms"] = ks.shading_ms();
    v.json["kernel"] = {{"resolve_ms", ks.resolve_ms},
                        {"shade_ms", ks.shade_ms},
                        {"transfer_ms", ks.transfer_ms},
                        {"host_ms", ks.host_ms},
                        {"bands", ks.bands},
                        {"light_culling", ks.culled ? "clustered" : "off"},
                        {"cull_ms", ks.cull_ms},
                        {"lights_per_point", ks.lights_per_point()}};
    v.json["reference_ms"] = reference_ms;

    // SPEC §6, the second half: each approximation against the exact model, both from the
    // reference; the kernels' exact path is timed beside it for the speed it buys.
    // Each kind is judged alone: the environment's with every light unshadowed (the local
    // model), the shadows' against the exact V with every other approximation kept.
    const std::vector<ApproximationUse> uses = approximations_in(scene);
    nlohmann::json approx = nlohmann::json::object();
    std::unique_ptr<Scene> exact;  // every approximation but the shadows replaced, made once
    std::unique_ptr<reference::Image> exact_ref;
    double exact_reference_ms = 0;
    for (const ApproximationUse& u : uses) {
        if (u.kind == "shadows") {
            clock.restart();
            const reference::ExactVisibility exact_v(scene);
            reference::Shadowing exact_mode;
            exact_mode.mode = reference::Shadowing::Mode::Exact;
            exact_mode.exact = &exact_v;
            const reference::Image exact_v_ref = reference::shade(scene, vis, 0, exact_mode);
            const double exact_v_ms = clock.ms();
            const reference::VisibilityMismatch mm =
                reference::visibility_mismatch(scene, vis, fl.maps, exact_v);
            nlohmann::json a = approximation_errors(v.reference, exact_v_ref, v.kernel);
            a["method"] = u.method;
            a["visibility_mismatch"] = mm.fraction();
            a["mismatched_pixels"] = mm.mismatched;
            size_t maps = 0;
            for (const auto& m : fl.maps.per_light) maps += m.size();
            a["maps"] = maps;
            a["shadow_maps_ms"] = fl.maps.raster_ms;
            a["kernel_ms"] = ks.shading_ms();
            a["exact_reference_ms"] = exact_v_ms;
            approx[u.kind] = a;
            continue;
        }
        if (!exact_ref) {
            exact = std::make_unique<Scene>(exact_scene(scene));
            clock.restart();
            exact_ref = std::make_unique<reference::Image>(reference::shade(*exact, vis));
            exact_reference_ms = clock.ms();
        }
        // The kernels have an exact path for environment lights only (an area light's exact
        // integral is the reference's quadrature): timed for that kind.
        FrameStats es;
        if (u.kind == "environment") {
            const DeviceLights exact_lights = upload_lights(*rt_, pack_lights(*exact));
            ImageAccumulator exact_kernel(vis.width, vis.height, false);
            es = shader_->shade_frame(*exact, device, exact_lights, vis, false, exact_kernel);
        }
        // With shadows on, this kind is judged in the local model: the reference unshadowed.
        nlohmann::json a =
            shadows ? approximation_errors(reference::shade(scene, vis), *exact_ref, v.kernel)
                    : approximation_errors(v.reference, *exact_ref, v.kernel);
        a["method"] = u.method;
        a["kernel_ms"] = ks.shading_ms();
        if (u.kind == "environment") a["exact_kernel_ms"] = es.shading_ms();
        a["exact_reference_ms"] = exact_reference_ms;
        approx[u.kind] = a;
    }
    if (!uses.empty()) v.json["approximations"] = approx;

    if (!settings.report_dir.empty()) {
        ReportInputs in;
        in.kernel = &v.kernel;
        in.reference = &v.reference;
        in.metrics = &v.metrics;
        in.scene = &scene;
        in.vis = &vis;
        in.summary = v.json;
        write_report(settings.report_dir, in);
    }
    recycle(std::move(fl));
    return v;
}

}  // namespace clshade
