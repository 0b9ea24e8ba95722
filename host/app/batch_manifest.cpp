#include "host/app/batch_manifest.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "loaders/image_io.h"
#include "loaders/json_reader.h"
#include "loaders/scene_loader.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kMaxImageSide = 16384;  // SPEC §2

std::string fmt(double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
}

// Typed reads out of the manifest; every failure names its key path (as the scene loader does).
using Reader = JsonReader;
const char* type_name(const json& j) { return json_type_name(j); }

// An output path relative to DIR that cannot leave it: relative, no `..`, a file name at the end.
std::string checked_output(const Reader& r, const std::string& name, const std::string& at) {
    const fs::path p(name);
    if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
        r.fail(at, "\"" + name +
                       "\" is an absolute path; outputs are written under the output folder (-o "
                       "DIR) only");
    for (const fs::path& part : p)
        if (part == "..")
            r.fail(at,
                   "\"" + name +
                       "\" leaves the output folder (`..`); outputs are written under -o DIR only");
    const fs::path normal = p.lexically_normal();
    if (normal.empty() || normal == "." || !normal.has_filename() || normal.filename() == ".")
        r.fail(at, "\"" + name + "\" names no file");
    try {
        check_output_path(normal.filename().string(),
                          false);  // the format (folders are made later)
    } catch (const InputError&) {
        r.fail(at, "\"" + name + "\": unsupported output format (use .exr, .png, .jpg or .jpeg)");
    }
    return normal.generic_string();
}

std::vector<CameraKey> read_camera_path(const Reader& r, const json& j, const std::string& at) {
    if (!j.is_array())
        r.fail(at, std::string("expected an array of camera keys, got ") + type_name(j));
    if (j.empty()) r.fail(at, "needs at least one key");
    std::vector<CameraKey> keys;
    for (size_t k = 0; k < j.size(); ++k) {
        const std::string kat = index_path(at, k);
        r.object(j[k], kat, {"t", "position", "look_at"});
        CameraKey key;
        key.t = r.number(r.required(j[k], kat, "t"), key_path(kat, "t"));
        key.position = r.vec3(r.required(j[k], kat, "position"), key_path(kat, "position"));
        key.look_at = r.vec3(r.required(j[k], kat, "look_at"), key_path(kat, "look_at"));
        if (!keys.empty() && !(key.t > keys.back().t))
            r.fail(key_path(kat, "t"), "must be greater than the previous key's t (" +
                                           fmt(keys.back().t) + "), got " + fmt(key.t));
        if (key.position == key.look_at)
            r.fail(key_path(kat, "look_at"), "must differ from position");
        keys.push_back(key);
    }
    return keys;
}

BatchJob read_job(const Reader& r, const json& j, const std::string& at, const fs::path& folder,
                  std::string& output) {
    r.object(j, at, {"scene", "output", "width", "height", "exposure", "frames"});
    BatchJob job;
    job.scene_name = r.non_empty_string(r.required(j, at, "scene"), key_path(at, "scene"));
    fs::path scene(job.scene_name);
    if (!scene.is_absolute()) scene = folder / scene;
    job.scene = scene.lexically_normal().string();
    output = r.non_empty_string(r.required(j, at, "output"), key_path(at, "output"));
    if (const json* w = Reader::optional(j, "width"))
        job.width = r.integer(*w, key_path(at, "width"), 1, kMaxImageSide);
    if (const json* h = Reader::optional(j, "height"))
        job.height = r.integer(*h, key_path(at, "height"), 1, kMaxImageSide);
    if (const json* e = Reader::optional(j, "exposure")) {
        const double v = r.number(*e, key_path(at, "exposure"));
        if (std::abs(v) > 64)
            r.fail(key_path(at, "exposure"),
                   "must be a number of stops in [-64, 64], got " + fmt(v));
        job.exposure = static_cast<float>(v);
    }
    if (const json* f = Reader::optional(j, "frames")) {
        const std::string fat = key_path(at, "frames");
        r.object(*f, fat, {"count", "camera_path"});
        job.frame_count =
            r.integer(r.required(*f, fat, "count"), key_path(fat, "count"), 1, kMaxFramesPerJob);
        job.camera_path =
            read_camera_path(r, r.required(*f, fat, "camera_path"), key_path(fat, "camera_path"));
    }
    return job;
}

// The one run of '#' in a pattern: [first, first + length).
bool hash_run(const std::string& s, size_t& first, size_t& length) {
    first = s.find('#');
    if (first == std::string::npos) return false;
    const size_t end = s.find_first_not_of('#', first);
    length = (end == std::string::npos ? s.size() : end) - first;
    return true;
}

}  // namespace

std::string expand_frame_pattern(const std::string& pattern, int frame) {
    size_t first = 0, length = 0;
    if (!hash_run(pattern, first, length)) return pattern;
    std::string number = std::to_string(frame);
    if (number.size() < length) number.insert(0, length - number.size(), '0');
    return pattern.substr(0, first) + number + pattern.substr(first + length);
}

BatchManifest read_manifest(const std::string& path) {
    const json doc = read_json_file(path, "manifest");
    const Reader r(path);
    r.object(doc, "", {"jobs"});
    const json& jobs = r.required(doc, "", "jobs");
    if (!jobs.is_array())
        r.fail("jobs", std::string("expected an array of jobs, got ") + type_name(jobs));
    if (jobs.empty()) r.fail("jobs", "a manifest needs at least one job");

    BatchManifest m;
    m.path = path;
    const fs::path folder = fs::path(path).parent_path();
    std::map<std::string, std::string> taken;  // output -> who writes it
    for (size_t i = 0; i < jobs.size(); ++i) {
        const std::string at = index_path("jobs", i);
        std::string output;
        BatchJob job = read_job(r, jobs[i], at, folder, output);
        const std::string oat = key_path(at, "output");
        const std::string checked = checked_output(r, output, oat);
        size_t first = 0, length = 0;
        const bool has_run = hash_run(checked, first, length);
        if (job.frame_count > 0) {
            if (!has_run)
                r.fail(oat, "\"" + output +
                                "\" needs a frame-number pattern such as walk_####.png for its " +
                                std::to_string(job.frame_count) + " frames");
            if (checked.find('#', first + length) != std::string::npos)
                r.fail(oat, "\"" + output +
                                "\" has more than one run of '#' (the frame number goes in one)");
        }
        const size_t images = job.frame_count > 0 ? static_cast<size_t>(job.frame_count) : 1;
        if (m.outputs.size() + images > kMaxOutputs)
            r.fail(job.frame_count > 0 ? key_path(at, "frames.count") : at,
                   "the manifest asks for " + std::to_string(m.outputs.size() + images) +
                       " images up to here, more than " + std::to_string(kMaxOutputs) + " in all");
        auto claim = [&](const std::string& out, const std::string& who) {
            auto [it, fresh] = taken.emplace(out, who);
            if (!fresh) r.fail(oat, "\"" + out + "\" is also written by " + it->second);
        };
        if (job.frame_count == 0) {
            claim(checked, at);
            BatchOutput o;
            o.index = m.outputs.size();
            o.job = i;
            o.output = checked;
            m.outputs.push_back(o);
        } else {
            const std::vector<double> times = frame_times(job.camera_path, job.frame_count);
            for (int f = 0; f < job.frame_count; ++f) {
                BatchOutput o;
                o.index = m.outputs.size();
                o.job = i;
                o.frame = f;
                o.output = expand_frame_pattern(checked, f);
                claim(o.output, at + " frame " + std::to_string(f));
                o.has_pose = true;
                o.pose = camera_at(job.camera_path, times[static_cast<size_t>(f)]);
                // A view direction shorter than float precision at this scale cannot be framed.
                const double scale =
                    std::max({1.0, glm::length(o.pose.position), glm::length(o.pose.look_at)});
                if (glm::length(o.pose.position - o.pose.look_at) <= 1e-6 * scale)
                    r.fail(key_path(at, "frames.camera_path"),
                           "frame " + std::to_string(f) +
                               " (t = " + fmt(times[static_cast<size_t>(f)]) +
                               ") has its camera position at its look_at point");
                m.outputs.push_back(std::move(o));
            }
        }
        m.jobs.push_back(std::move(job));
    }
    return m;
}

}  // namespace clshade
