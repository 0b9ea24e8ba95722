#include "host/app/commands.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>

#include <nlohmann/json.hpp>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/environment.h"
#include "loaders/image_io.h"
#include "host/gpu/shader.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "host/raster/raster.h"
#include "common/errors.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

void print_warnings(const Scene& scene, std::ostream& err) {
    for (const std::string& w : scene.warnings) err << "clshade: warning: " << w << "\n";
}

Scene load(const std::string& path, const CommonOptions& o, std::ostream& err) {
    SceneLoadOptions lo;
    lo.width = o.width;
    lo.height = o.height;
    Scene scene = load_scene(path, lo);
    print_warnings(scene, err);
    return scene;
}

std::string light_type_name(LightType t) {
    switch (t) {
        case LightType::Point: return "point";
        case LightType::Spot: return "spot";
        case LightType::Directional: return "directional";
        case LightType::Environment: return "environment";
    }
    return "unknown";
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
            j.push_back({{"index", d.index}, {"platform", d.platform}, {"name", d.name},
                         {"type", d.type}, {"version", d.version},
                         {"compute_units", d.compute_units}});
        out << j.dump(2) << "\n";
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
    ClRuntime rt(o.device);
    KernelShader shader(rt);

    auto t0 = Clock::now();
    VisibilityBuffer vis = rasterize(scene);
    double raster_ms = ms_since(t0);
    ShadedImage img = shader.shade(scene, vis, o.aov);
    WriteOptions wo;
    wo.exposure = o.exposure;
    wo.aov = o.aov;
    write_image(o.output, img, wo);
    out << "clshade: " << o.output << ": " << scene.triangles.size() << " triangles, "
        << scene.lights.size() << " lights, " << vis.width << "x" << vis.height << ", raster "
        << std::fixed << std::setprecision(1) << raster_ms << " ms, shade " << img.shade_ms
        << " ms (build " << rt.build_ms() << " ms, " << rt.device().name << ")\n";
    return 0;
}

int cmd_info(const std::string& path, bool json, std::ostream& out, std::ostream& err) {
    Scene scene = load_scene(path);
    nlohmann::json lights = nlohmann::json::array();
    std::map<std::string, int> by_type;
    for (const Light& l : scene.lights) {
        ++by_type[light_type_name(l.type)];
        lights.push_back(light_type_name(l.type));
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
        {"warnings", scene.warnings}};
    if (json) {
        out << j.dump(2) << "\n";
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
    out << "\n  bounds:    " << j["bounds"].dump() << "\n"
        << "  camera:    " << scene.camera.width << "x" << scene.camera.height << ", fov "
        << scene.camera.fov_y_deg << "\n"
        << "  specular:  " << j["specular"].get<std::string>() << "\n";
    return 0;
}

int cmd_validate(const ValidateOptions& o, std::ostream& out, std::ostream& err) {
    if (!(o.rel_tol > 0) || !std::isfinite(o.rel_tol))
        throw InputError("--rel-tol", "", "must be a positive finite number");
    Scene scene = load(o.scene, o, err);
    ClRuntime rt(o.device);
    KernelShader shader(rt);
    auto t0 = Clock::now();
    VisibilityBuffer vis = rasterize(scene);
    double raster_ms = ms_since(t0);
    // A fast environment method is not what SPEC §3.3 defines: pass/fail checks the kernels'
    // exact path against the reference, and the fast method's error against that exact image is
    // reported beside it (docs/environment.md).
    const bool fast_env = has_fast_environment(scene);
    ShadedImage kimg = fast_env ? shader.shade(with_exact_environment(scene), vis, true)
                                : shader.shade(scene, vis);
    nlohmann::json fast_block;
    if (fast_env) {
        ShadedImage fimg = shader.shade(scene, vis);
        fast_block = {{"kernel_ms", fimg.shade_ms}, {"exact_kernel_ms", kimg.shade_ms},
                      {"errors", fast_vs_exact_errors(fimg, kimg)}};
        for (const Light& l : scene.lights)
            if (l.type == LightType::Environment && l.method != "exact") fast_block["method"] = l.method;
    }
    t0 = Clock::now();
    reference::Image rimg = reference::shade(scene, vis);
    double ref_ms = ms_since(t0);
    ValidationMetrics m = compare_images(kimg, rimg, o.rel_tol);
    if (!o.report_dir.empty()) {
        ReportInputs in;
        in.kernel = &kimg;
        in.reference = &rimg;
        in.metrics = &m;
        in.scene = &scene;
        in.vis = &vis;
        write_report(o.report_dir, in);
    }
    if (o.json) {
        nlohmann::json j = metrics_json(m);
        j["scene"] = scene.path;
        j["device"] = rt.device().name;
        j["raster_ms"] = raster_ms;
        j["kernel_ms"] = kimg.shade_ms;
        j["reference_ms"] = ref_ms;
        if (fast_env) j["fast_environment"] = fast_block;
        out << j.dump(2) << "\n";
    } else {
        out << "clshade validate: " << scene.path << ": " << (m.pass ? "PASS" : "FAIL") << "\n"
            << "  covered " << m.covered << " of " << m.pixels << " pixels, max rel "
            << std::scientific << std::setprecision(3) << m.max_rel_err << " (tol " << m.rel_tol
            << ") at [" << m.worst_x << ", " << m.worst_y << "], mean rel " << m.mean_rel_err
            << ", max abs " << m.max_abs_err << ", rmse " << m.rmse << ", psnr " << std::fixed
            << std::setprecision(1) << m.psnr_db << " dB, failing pixels " << m.failing_pixels
            << "\n";
        if (fast_env) {
            out << "  fast environment (" << fast_block["method"].get<std::string>()
                << ") vs exact, rel error mean / p99:";
            for (const auto& [range, e] : fast_block["errors"].items())
                if (e.contains("mean_rel_err"))
                    out << " " << range << " " << std::scientific << std::setprecision(2)
                        << e["mean_rel_err"].get<double>() << " / " << e["p99_rel_err"].get<double>();
            out << std::fixed << std::setprecision(1) << " (" << fast_block["kernel_ms"].get<double>()
                << " ms vs " << kimg.shade_ms << " ms exact)\n";
        }
    }
    return m.pass ? 0 : 1;
}

}  // namespace clshade
