#include "host/app/batch.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "common/files.h"
#include "common/interrupt.h"
#include "common/timer.h"
#include "host/app/batch_manifest.h"
#include "host/app/pipeline.h"
#include "host/app/progress.h"
#include "host/gpu/cl_runtime.h"
#include "host/raster/raster.h"
#include "loaders/asset_cache.h"
#include "loaders/image_io.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;
// A FIFO of at most `capacity` items between one producer and one consumer. close() wakes both
// sides: pop() still drains what is queued, push() then refuses (the consumer gave up).
template <class T>
class BoundedQueue {
public:
    explicit BoundedQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}
    bool push(T item) {
        std::unique_lock<std::mutex> lock(mutex_);
        not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
        if (closed_) return false;
        items_.push_back(std::move(item));
        not_empty_.notify_one();
        return true;
    }
    std::optional<T> pop() {
        std::unique_lock<std::mutex> lock(mutex_);
        not_empty_.wait(lock, [&] { return closed_ || !items_.empty(); });
        if (items_.empty()) return std::nullopt;
        T item = std::move(items_.front());
        items_.pop_front();
        not_full_.notify_one();
        return item;
    }
    void close() {
        std::lock_guard<std::mutex> lock(mutex_);
        closed_ = true;
        not_full_.notify_all();
        not_empty_.notify_all();
    }

private:
    size_t capacity_;
    std::mutex mutex_;
    std::condition_variable not_full_, not_empty_;
    std::deque<T> items_;
    bool closed_ = false;
};

// One output of this run.
struct Work {
    const BatchOutput* out;
    std::string path;  // DIR/output
    std::string cache_key;
    bool skip = false;
};

// What the loader thread hands the shader.
struct Ready {
    size_t work = 0;
    std::shared_ptr<const Scene> scene;
    std::shared_ptr<const Scene> base;  // the cached scene `scene` is (a camera-path copy of):
                                        // frames of one base share its device upload
    VisibilityBuffer vis;
    std::string error;                  // non-empty: the job failed before shading
    std::vector<std::string> warnings;  // the scene's warnings, on its first load only
    double seconds = 0;                 // load + raster
};

// Whole scenes, keyed by resolved path and size overrides; a failed load is cached as its error.
// Below them, `assets` shares what different scene files name alike (OBJ meshes, MTL libraries,
// environment images) for the whole batch.
struct SceneCache {
    struct Entry {
        std::shared_ptr<const Scene> scene;
        std::string error;
    };
    std::map<std::string, Entry> entries;
    std::map<std::string, size_t> last_use;  // key -> the last work index that needs it
    size_t loads = 0, hits = 0;
    AssetCache assets;
};

std::string cache_key(const BatchJob& job) {
    return job.scene + "\n" + std::to_string(job.width) + "x" + std::to_string(job.height);
}

// Loads (or finds) the scene, applies the frame's camera, rasterizes.
Ready prepare(const std::vector<Work>& work, size_t w, const BatchManifest& m, SceneCache& cache) {
    const Stopwatch t0;
    Ready r;
    r.work = w;
    const Work& wk = work[w];
    const BatchJob& job = m.jobs[wk.out->job];
    try {
        auto it = cache.entries.find(wk.cache_key);
        if (it != cache.entries.end()) {
            ++cache.hits;
        } else {
            ++cache.loads;
            SceneCache::Entry e;
            try {
                SceneLoadOptions lo;
                lo.width = job.width;
                lo.height = job.height;
                auto s = std::make_shared<Scene>(load_scene(job.scene, lo, &cache.assets));
                r.warnings = s->warnings;
                e.scene = std::move(s);
            } catch (const InputError& ex) {
                e.error = ex.what();
            }
            it = cache.entries.emplace(wk.cache_key, std::move(e)).first;
        }
        if (!it->second.error.empty()) {
            r.error = it->second.error;
        } else if (wk.out->has_pose) {
            auto s = std::make_shared<Scene>(*it->second.scene);  // geometry shared by value
            s->camera.position = glm::vec3(wk.out->pose.position);
            s->camera.look_at = glm::vec3(wk.out->pose.look_at);
            r.scene = std::move(s);
            r.base = it->second.scene;
        } else {
            r.scene = it->second.scene;
            r.base = it->second.scene;
        }
        if (cache.last_use[wk.cache_key] == w) cache.entries.erase(wk.cache_key);
        if (r.scene) r.vis = rasterize(*r.scene);
    } catch (const std::exception& ex) {
        r.scene.reset();
        r.error = ex.what();
    }
    r.seconds = t0.seconds();
    return r;
}

// True when `p` (made absolute through existing symlinks) lies inside the folder `root`.
bool inside(const fs::path& root, const fs::path& p) {
    std::error_code ec;
    const fs::path canon = fs::weakly_canonical(p, ec);
    if (ec) return false;
    auto r = root.begin();
    auto c = canon.begin();
    for (; r != root.end(); ++r, ++c)
        if (c == canon.end() || *r != *c) return false;
    return true;
}

}  // namespace

Shard parse_shard(const std::string& text) {
    Shard s;
    if (text.empty()) return s;
    const size_t slash = text.find('/');
    auto digits = [](const std::string& d) {
        return !d.empty() && d.size() <= 9 &&
               d.find_first_not_of("0123456789") == std::string::npos;
    };
    if (slash == std::string::npos || !digits(text.substr(0, slash)) ||
        !digits(text.substr(slash + 1)))
        throw InputError(
            "--shard", "",
            "expected i/n (this run's shard i of n, 0 <= i < n), got \"" + text + "\"");
    s.index = std::stoul(text.substr(0, slash));
    s.count = std::stoul(text.substr(slash + 1));
    if (s.count < 1) throw InputError("--shard", "", "n must be at least 1, got \"" + text + "\"");
    if (s.index >= s.count)
        throw InputError(
            "--shard", "",
            "i must be less than n (shards are numbered from 0), got \"" + text + "\"");
    return s;
}

std::string batch_report_name(const Shard& shard) {
    if (shard.count <= 1) return "batch-report.json";
    return "batch-report.shard-" + std::to_string(shard.index) + "-of-" +
           std::to_string(shard.count) + ".json";
}

int cmd_batch(const BatchOptions& o, std::ostream& out, std::ostream& err) {
    const Stopwatch start;
    const Shard shard = parse_shard(o.shard);
    if (o.out_dir.empty()) throw InputError("-o", "", "the output folder must not be empty");
    if (!(o.rel_tol > 0) || !std::isfinite(o.rel_tol))
        throw InputError("--rel-tol", "", "must be a positive finite number");
    const BatchManifest m = read_manifest(o.manifest);
    const fs::path dir(o.out_dir);
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw InputError(o.out_dir, "", "not a folder (-o names the folder the batch writes into)");

    // This run's outputs, in manifest order.
    std::vector<Work> work;
    for (const BatchOutput& out_item : m.outputs) {
        if (out_item.index % shard.count != shard.index) continue;
        Work w;
        w.out = &out_item;
        w.path = (dir / out_item.output).string();
        w.cache_key = cache_key(m.jobs[out_item.job]);
        w.skip = o.skip_existing && fs::is_regular_file(w.path, ec);
        work.push_back(std::move(w));
    }
    SceneCache cache;
    std::map<size_t, size_t> outputs_left;  // job -> outputs of it still to finish in this run
    for (size_t w = 0; w < work.size(); ++w) {
        ++outputs_left[work[w].out->job];
        if (!work[w].skip) cache.last_use[work[w].cache_key] = w;
    }
    const size_t jobs_in_run = outputs_left.size();

    // The device and the programs, once for the whole batch (a missing device: exit 2, nothing
    // written).
    FramePipeline pipeline(o.device);
    ClRuntime& rt = pipeline.runtime();
    fs::create_directories(dir, ec);
    if (ec) throw InputError(o.out_dir, "", "cannot create the output folder: " + ec.message());
    // A folder nothing can be written into (read-only, full, not ours): say so before any work.
    if (const std::string problem = folder_write_problem(dir.string()); !problem.empty())
        throw InputError(o.out_dir, "", "cannot write into the output folder: " + problem);
    const fs::path root = fs::weakly_canonical(dir);
    // What killed runs left (docs/batch.md, "After a kill"): their temporaries, once their process
    // is gone. A live shard's are left alone.
    const size_t stale_removed = remove_stale_temporaries(dir.string(), true);
    if (stale_removed > 0 && !o.quiet)
        out << "clshade batch: removed " << stale_removed << " stale temporar"
            << (stale_removed == 1 ? "y" : "ies") << " left in " << o.out_dir
            << " by clshade processes that are gone\n";

    Progress progress(
        out,
        o.quiet ? Progress::Mode::None : (o.terminal ? Progress::Mode::Bar : Progress::Mode::Lines),
        work.size(), jobs_in_run);

    BoundedQueue<Ready> queue(o.queue_depth);
    std::thread loader([&] {
        for (size_t w = 0; w < work.size(); ++w) {
            if (interrupt_signal()) break;  // the main loop stops too
            Ready r;
            r.work = w;
            if (!work[w].skip) r = prepare(work, w, m, cache);
            if (!queue.push(std::move(r))) return;
        }
        queue.close();
    });
    struct JoinGuard {  // the loader never outlives this function, even when shading throws
        BoundedQueue<Ready>& q;
        std::thread& t;
        ~JoinGuard() {
            q.close();
            if (t.joinable()) t.join();
        }
    } guard{queue, loader};

    nlohmann::json entries = nlohmann::json::array();
    std::map<size_t, nlohmann::json> jobs;
    size_t ok = 0, failed = 0, skipped = 0, validation_failed = 0, rendered = 0;
    int interrupted = 0;  // the signal that stopped the batch (common/interrupt.h)
    std::string stopped;  // the folder no output can be written into any more (a full disk)
    while (std::optional<Ready> r = queue.pop()) {
        if ((interrupted = interrupt_signal()) != 0) break;
        const Work& wk = work[r->work];
        const BatchOutput& bo = *wk.out;
        const BatchJob& job = m.jobs[bo.job];
        if (!o.quiet && !r->warnings.empty()) {
            progress.clear_line();
            for (const std::string& wmsg : r->warnings) err << "clshade: warning: " << wmsg << "\n";
        }
        const Stopwatch t0;
        nlohmann::json e = {
            {"index", bo.index},
            {"job", bo.job},
            {"frame", bo.frame < 0 ? nlohmann::json(nullptr) : nlohmann::json(bo.frame)},
            {"scene", job.scene_name},
            {"output", bo.output}};
        std::string status, error;
        if (wk.skip) {
            status = "skipped";
        } else if (!r->error.empty()) {
            status = "failed";
            error = r->error;
        } else {
            try {
                if (!inside(root, fs::path(wk.path).parent_path()))
                    throw InputError(
                        wk.path, "",
                        "leaves the output folder through a symbolic link; not written");
                fs::create_directories(fs::path(wk.path).parent_path());
                WriteOptions wo;
                wo.exposure = job.exposure;
                if (o.validate) {  // what `clshade validate` does, and the kernel image written
                    ValidateSettings vs;
                    vs.rel_tol = o.rel_tol;
                    const Validation v = pipeline.validate(*r->scene, r->vis, vs, r->base.get());
                    write_image(wk.path, v.kernel, wo);
                    e["validation"] = v.json;
                    if (!v.metrics.pass) ++validation_failed;
                } else {
                    pipeline.render(*r->scene, r->vis, wk.path, wo, r->base.get());
                }
                status = "ok";
                ++rendered;
            } catch (const Interrupted& ex) {  // between two bands: the temporary is gone
                interrupted = ex.signal();
                break;
            } catch (const UnwritableFolderError& ex) {
                // Nothing can be written there now (the disk is full, the file system went
                // read-only): every later output would fail the same way.
                status = "failed";
                error = ex.what();
                stopped = fs::path(wk.path).parent_path().string();
            } catch (const std::exception& ex) {
                status = "failed";
                error = ex.what();
            }
        }
        const double seconds = wk.skip ? 0.0 : r->seconds + t0.seconds();
        e["status"] = status;
        e["error"] = error.empty() ? nlohmann::json(nullptr) : nlohmann::json(error);
        e["seconds"] = seconds;
        if (status == "ok")
            ++ok;
        else if (status == "failed")
            ++failed;
        else
            ++skipped;
        if (status == "failed") {
            progress.clear_line();
            err << "clshade: error: " << bo.output << ": " << error << "\n";
        }

        nlohmann::json& js = jobs[bo.job];
        if (js.is_null())
            js = {{"job", bo.job}, {"scene", job.scene_name},
                  {"outputs", 0},  {"ok", 0},
                  {"failed", 0},   {"skipped", 0},
                  {"seconds", 0.0}};
        js["outputs"] = js["outputs"].get<size_t>() + 1;
        js[status] = js[status].get<size_t>() + 1;
        js["seconds"] = js["seconds"].get<double>() + seconds;
        entries.push_back(std::move(e));
        progress.output_done(bo.output, status, seconds, --outputs_left[bo.job] == 0,
                             status == "ok");
        if (!stopped.empty()) break;
    }
    if (!interrupted) interrupted = interrupt_signal();  // the loader stopped first
    progress.finish();
    const size_t done = entries.size(), not_done = work.size() - done;

    nlohmann::json job_list = nlohmann::json::array();
    for (auto& [index, js] : jobs) {
        js["status"] = js["failed"].get<size_t>() > 0
                           ? "failed"
                           : (js["ok"].get<size_t>() > 0 ? "ok" : "skipped");
        job_list.push_back(std::move(js));
    }
    const double total_seconds = start.seconds();
    const AssetCache::Stats assets = cache.assets.stats();
    auto counts = [](const AssetCache::Counts& c) {
        return nlohmann::json{{"loaded", c.loaded}, {"reused", c.reused}};
    };
    nlohmann::json report = {
        {"manifest", o.manifest},
        {"output_dir", o.out_dir},
        {"shard", {{"index", shard.index}, {"count", shard.count}}},
        {"device", rt.device().name},
        {"validate", o.validate},
        {"rel_tol", o.validate ? nlohmann::json(o.rel_tol) : nlohmann::json(nullptr)},
        {"summary",
         {{"jobs", jobs_in_run},
          {"outputs", work.size()},
          {"ok", ok},
          {"failed", failed},
          {"skipped", skipped},
          {"validation_failed", validation_failed},
          {"scene_loads", cache.loads},
          {"scene_cache_hits", cache.hits},
          {"assets_loaded", assets.files_loaded()},
          {"assets_reused", assets.files_reused()},
          {"assets",
           {{"obj", counts(assets.obj)},
            {"mtl", counts(assets.mtl)},
            {"environment_image", counts(assets.environment_image)},
            {"environment_reduced", counts(assets.environment_reduced)},
            {"evicted", assets.evicted}}},
          {"program_build_ms", rt.build_ms()},
          {"stale_temporaries_removed", stale_removed},
          {"interrupted",
           interrupted ? nlohmann::json(signal_name(interrupted)) : nlohmann::json(nullptr)},
          {"not_done", not_done},
          {"stopped", stopped.empty() ? nlohmann::json(nullptr) : nlohmann::json(stopped)},
          {"seconds", total_seconds},
          {"frames_per_second", total_seconds > 0 ? rendered / total_seconds : 0.0}}},
        {"jobs", std::move(job_list)},
        {"outputs", std::move(entries)}};
    const fs::path report_path = dir / batch_report_name(shard);
    if (!stopped.empty()) {  // exit 2 with what is left; the report too if it still fits
        std::string report_note = "report " + report_path.string();
        try {
            write_file_atomically(
                report_path.string(),
                report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
                "cannot write the batch report");
        } catch (const InputError&) {
            report_note = "no report written";
        }
        throw InputError(o.out_dir, "",
                         "the batch stopped: nothing can be written into " + stopped +
                             " now (the error above); " + std::to_string(done) + " of " +
                             std::to_string(work.size()) + " outputs done (" + std::to_string(ok) +
                             " ok, " + std::to_string(failed) + " failed), " +
                             std::to_string(not_done) + " not done, no partial file left; " +
                             report_note +
                             "; run the same command with --skip-existing once it is fixed");
    }
    write_file_atomically(
        (report_path).string(),
        report.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
        "cannot write the batch report");
    if (interrupted) {  // said even with --quiet: the batch did not finish
        err << "clshade: batch interrupted by " << signal_name(interrupted) << " after " << done
            << " of " << work.size() << " outputs (" << ok << " ok, " << failed << " failed, "
            << skipped << " skipped; " << not_done << " not done, no partial file left); report "
            << report_path.string() << "; run the same command with --skip-existing to finish\n";
        throw Interrupted(interrupted);
    }
    if (!o.quiet) {
        out << "clshade batch: " << work.size() << " outputs of " << jobs_in_run << " jobs: " << ok
            << " ok, " << failed << " failed, " << skipped << " skipped";
        if (o.validate) out << ", " << validation_failed << " failed validation";
        out << " in " << std::fixed << std::setprecision(2) << total_seconds << " s ("
            << std::setprecision(1) << (total_seconds > 0 ? rendered / total_seconds : 0.0)
            << " frames/s; " << cache.loads << " scene loads, " << assets.files_loaded()
            << " files read, " << assets.files_reused() << " reused); report "
            << report_path.string() << "\n";
    }
    return failed > 0 || validation_failed > 0 ? 1 : 0;
}

}  // namespace clshade
