#include "host/app/commands.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "common/files.h"
#include "host/app/pipeline.h"
#include "host/gpu/cl_runtime.h"
#include "loaders/image_io.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade {

namespace {

void print_warnings(const Scene& scene, std::ostream& err) {
    for (const std::string& w : scene.warnings) err << "clshade: warning: " << w << "\n";
}

Scene load(const std::string& path, const CommonOptions& o, std::ostream& err) {
    SceneLoadOptions lo;
    lo.width = o.width;
    lo.height = o.height;
    lo.strict = o.strict;
    Scene scene = load_scene(path, lo);
    print_warnings(scene, err);
    return scene;
}

}  // namespace

int cmd_devices(std::ostream& out, bool json) {
    std::vector<DeviceInfo> devices = list_devices();
    if (devices.empty())
        throw NoDeviceError(
            "no OpenCL device found: install PoCL's CPU driver (apt-get install pocl-opencl-icd, "
            "see scripts/setup.sh) or another OpenCL driver");
    if (json) {
        nlohmann::json j = nlohmann::json::array();
        for (const DeviceInfo& d : devices)
            j.push_back({{"index", d.index},
                         {"platform", d.platform},
                         {"name", d.name},
                         {"type", d.type},
                         {"version", d.version},
                         {"compute_units", d.compute_units}});
        out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return 0;
    }
    int platform = -1;
    for (const DeviceInfo& d : devices) {
        if (d.platform_index != platform) {
            platform = d.platform_index;
            out << "platform " << platform << ": " << d.platform << "\n";
        }
        out << "  [" << d.index << "] " << d.name << " (" << d.type << ", " << d.version << ", "
            << d.compute_units << " compute units)\n";
    }
    return 0;
}

int cmd_render(const RenderOptions& o, std::ostream& out, std::ostream& err) {
    check_output_path(o.output, o.aov);  // before any work: a bad -o fails fast
    if (!std::isfinite(o.exposure) || std::abs(o.exposure) > 64)
        throw InputError("--exposure", "", "must be a finite number of stops in [-64, 64]");
    Scene scene = load(o.scene, o, err);
    FramePipeline pipeline(o.device);
    const Rasterized r = FramePipeline::rasterize(scene);
    // A killed earlier render of the same file left its temporary: remove it (docs/batch.md).
    const std::string out_dir = std::filesystem::path(o.output).parent_path().string();
    if (const size_t n = remove_stale_temporaries(out_dir.empty() ? "." : out_dir, false, o.output))
        err << "clshade: removed " << n << " stale temporar" << (n == 1 ? "y" : "ies") << " of "
            << o.output << " left by clshade processes that are gone\n";
    WriteOptions wo;
    wo.exposure = o.exposure;
    wo.aov = o.aov;
    const FrameStats st = pipeline.render(scene, r.vis, o.output, wo);
    out << "clshade: " << o.output << ": " << scene.triangles.size() << " triangles, "
        << scene.lights.size() << " lights, " << r.vis.width << "x" << r.vis.height << ", raster "
        << std::fixed << std::setprecision(1) << r.raster_ms << " ms, shade " << st.shading_ms()
        << " ms (kernels " << st.resolve_ms + st.shade_ms << " ms";
    if (st.culled)
        out << ", light culling " << st.cull_ms << " ms, " << std::setprecision(1)
            << st.lights_per_point() << " point/spot lights a pixel";
    out << "), write " << st.sink_ms << " ms (build " << pipeline.runtime().build_ms() << " ms, "
        << pipeline.runtime().device().name << ")\n";
    return 0;
}

int cmd_info(const std::string& path, bool json, std::ostream& out, std::ostream& err,
             bool strict) {
    SceneLoadOptions lo;
    lo.strict = strict;
    Scene scene = load_scene(path, lo);
    nlohmann::json lights = nlohmann::json::array();
    std::map<std::string, int> by_type;
    for (const Light& l : scene.lights) {
        ++by_type[l.type_name()];
        lights.push_back(l.type_name());
    }
    nlohmann::json materials = nlohmann::json::array();
    for (const Material& m : scene.materials) materials.push_back(m.name);
    const Bounds& b = scene.bounds;
    nlohmann::json j = {
        {"scene", scene.path},
        {"triangles", scene.triangles.size()},
        {"vertices", scene.positions.size()},
        {"meshes", scene.mesh_count},
        {"materials", scene.materials.size()},
        {"material_names", materials},
        {"lights", scene.lights.size()},
        {"lights_by_type", by_type},
        {"bounds", {{b.min.x, b.min.y, b.min.z}, {b.max.x, b.max.y, b.max.z}}},
        {"camera",
         {{"position", {scene.camera.position.x, scene.camera.position.y, scene.camera.position.z}},
          {"look_at", {scene.camera.look_at.x, scene.camera.look_at.y, scene.camera.look_at.z}},
          {"fov_y_deg", scene.camera.fov_y_deg},
          {"width", scene.camera.width},
          {"height", scene.camera.height}}},
        {"specular", scene.specular == SpecularModel::Phong ? "phong" : "blinn-phong"},
        {"textures", scene.textures.size()},
        {"texture_filter",
         scene.texture_filter == TextureFilter::Anisotropic ? "anisotropic" : "trilinear"},
        {"warnings", scene.warnings}};
    if (json) {
        out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return 0;
    }
    print_warnings(scene, err);
    out << scene.path << "\n"
        << "  triangles: " << scene.triangles.size() << "\n"
        << "  meshes:    " << scene.mesh_count << "\n"
        << "  materials: " << scene.materials.size() << " (";
    for (size_t i = 0; i < scene.materials.size(); ++i)
        out << (i ? ", " : "") << scene.materials[i].name;
    out << ")\n  lights:    " << scene.lights.size();
    for (const auto& [type, n] : by_type) out << ", " << n << " " << type;
    out << "\n  bounds:    "
        << j["bounds"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n"
        << "  camera:    " << scene.camera.width << "x" << scene.camera.height << ", fov "
        << scene.camera.fov_y_deg << "\n"
        << "  specular:  " << j["specular"].get<std::string>() << "\n";
    return 0;
}

int cmd_validate(const ValidateOptions& o, std::ostream& out, std::ostream& err) {
    if (!(o.rel_tol > 0) || !std::isfinite(o.rel_tol))
        throw InputError("--rel-tol", "", "must be a positive finite number");
    Scene scene = load(o.scene, o, err);
    FramePipeline pipeline(o.device);
    const Rasterized r = FramePipeline::rasterize(scene);
    ValidateSettings vs;
    vs.rel_tol = o.rel_tol;
    vs.report_dir = o.report_dir;
    vs.context = {{"scene", scene.path},
                  {"device", pipeline.runtime().device().name},
                  {"raster_ms", r.raster_ms}};
    const Validation v = pipeline.validate(scene, r.vis, vs);
    const ValidationMetrics& m = v.metrics;
    if (o.json) {
        out << v.json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
        return m.pass ? 0 : 1;
    }
    out << "clshade validate: " << scene.path << ": " << (m.pass ? "PASS" : "FAIL") << "\n"
        << "  covered " << m.covered << " of " << m.pixels << " pixels, max rel " << std::scientific
        << std::setprecision(3) << m.max_rel_err << " (tol " << m.rel_tol << ") at [" << m.worst_x
        << ", " << m.worst_y << "], mean rel " << m.mean_rel_err << ", max abs " << m.max_abs_err
        << ", rmse " << m.rmse << ", psnr " << std::fixed << std::setprecision(1) << m.psnr_db
        << " dB, failing pixels " << m.failing_pixels << "\n";
    if (v.json.contains("approximations"))
        for (const auto& [kind, a] : v.json["approximations"].items()) {
            out << "  " << kind << " approximation (" << a["method"].get<std::string>()
                << ") vs exact, rel error mean / p99:";
            if (a.contains("mean_rel_err"))
                out << " all " << std::scientific << std::setprecision(2)
                    << a["mean_rel_err"].get<double>() << " / " << a["p99_rel_err"].get<double>();
            for (const auto& [range, e] : a["by_material"].items())
                if (e.contains("mean_rel_err"))
                    out << ", " << range << " " << std::scientific << std::setprecision(2)
                        << e["mean_rel_err"].get<double>() << " / "
                        << e["p99_rel_err"].get<double>();
            out << std::fixed << std::setprecision(1) << " (kernels "
                << a["kernel_ms"].get<double>() << " ms vs " << a["exact_kernel_ms"].get<double>()
                << " ms exact)\n";
        }
    return m.pass ? 0 : 1;
}

}  // namespace clshade
