// clshade — command line (SPEC §5). Exit status: 0 success, 1 validation failed, 2 bad input or
// usage (one line on stderr naming the file and the place), 3 an internal or device failure.
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/errors.h"
#include "common/interrupt.h"
#include "host/app/batch.h"
#include "host/app/commands.h"
#include "host/gpu/cl_runtime.h"

namespace {

void add_common(CLI::App* cmd, clshade::CommonOptions& o) {
    cmd->add_option("--width", o.width, "Override the image width (1..16384)")
        ->check(CLI::Range(1, 16384));
    cmd->add_option("--height", o.height, "Override the image height (1..16384)")
        ->check(CLI::Range(1, 16384));
    cmd->add_option("--device", o.device, "OpenCL device index (see `clshade devices`)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_flag("--strict", o.strict,
                  "A missing texture file or an unsupported MTL map option is an error (exit 2)");
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "clshade — OpenCL Blinn-Phong shading over many lights, validated against a "
        "double-precision reference"};
    app.require_subcommand(1);

    bool devices_json = false;
    CLI::App* devices = app.add_subcommand("devices", "List OpenCL platforms and devices");
    devices->add_flag("--json", devices_json, "Print JSON");

    clshade::RenderOptions render;
    CLI::App* render_cmd = app.add_subcommand("render", "Render a scene (.json or bare .obj)");
    render_cmd->add_option("scene", render.scene, "Scene file (.json) or a bare .obj")->required();
    render_cmd->add_option("-o,--output", render.output, "Output image (.exr, .png, .jpg)")
        ->required();
    render_cmd->add_flag("--aov", render.aov, "Add AOV channels to an .exr output");
    render_cmd->add_option("--exposure", render.exposure, "Stops applied to PNG/JPEG output");
    add_common(render_cmd, render);

    std::string info_scene;
    bool info_json = false;
    CLI::App* info = app.add_subcommand("info", "Report what a scene holds");
    info->add_option("scene", info_scene, "Scene file (.json) or a bare .obj")->required();
    info->add_flag("--json", info_json, "Print JSON");
    bool info_strict = false;
    info->add_flag("--strict", info_strict,
                   "A missing texture file or an unsupported MTL map option is an error (exit 2)");

    clshade::ValidateOptions validate;
    CLI::App* validate_cmd =
        app.add_subcommand("validate", "Compare the kernels with the scalar reference");
    validate_cmd->add_option("scene", validate.scene, "Scene file (.json) or a bare .obj")
        ->required();
    validate_cmd->add_flag("--json", validate.json, "Print the metrics as one JSON object");
    validate_cmd->add_option("--report", validate.report_dir,
                             "Write kernel, reference and error-heatmap images to DIR");
    validate_cmd->add_option("--rel-tol", validate.rel_tol, "Largest rel error that passes")
        ->capture_default_str();
    add_common(validate_cmd, validate);

    clshade::BatchOptions batch;
    CLI::App* batch_cmd = app.add_subcommand(
        "batch",
        "Render every job and camera-path frame of a manifest into DIR (see docs/batch.md)");
    batch_cmd
        ->add_option("manifest", batch.manifest,
                     "Manifest (.json): {\"jobs\": [{\"scene\": ..., \"output\": ...}]}")
        ->required();
    batch_cmd
        ->add_option("-o,--output", batch.out_dir,
                     "Output folder: every output is written under it")
        ->required();
    batch_cmd->add_option(
        "--shard", batch.shard,
        "i/n: render only the outputs whose global index mod n is i (0 <= i < n)");
    batch_cmd->add_flag("--skip-existing", batch.skip_existing,
                        "Skip outputs that already exist (resume an interrupted batch)");
    batch_cmd->add_flag("--validate", batch.validate,
                        "Also validate each output as `clshade validate` does (SPEC 6)");
    batch_cmd
        ->add_option("--rel-tol", batch.rel_tol, "With --validate: largest rel error that passes")
        ->capture_default_str();
    batch_cmd->add_flag("--quiet", batch.quiet, "No progress bar, progress lines or summary");
    batch_cmd->add_option("--device", batch.device, "OpenCL device index (see `clshade devices`)")
        ->check(CLI::NonNegativeNumber);

    // CLI11 reports a misspelt command only as "a subcommand is required": name it instead.
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({})) {
            known = known || sub->get_name() == argv[1];
            names += (names.empty() ? "" : ", ") + sub->get_name();
        }
        if (!known) {
            std::cerr << "clshade: error: unknown command '" << argv[1] << "' (commands: " << names
                      << "; see clshade --help)\n";
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "clshade: error: " << e.what() << " (see clshade --help)\n";
        return 2;
    }

    bool finished = false;  // the command's work is done (a signal came after it)
    try {
        if (*devices) return clshade::cmd_devices(std::cout, devices_json);
        if (*render_cmd) {
            clshade::install_interrupt_handlers();
            const int status = clshade::cmd_render(render, std::cout, std::cerr);
            finished = true;
            clshade::throw_if_interrupted();  // a signal after the last band: the file is whole
            return status;
        }
        if (*info)
            return clshade::cmd_info(info_scene, info_json, std::cout, std::cerr, info_strict);
        if (*validate_cmd) return clshade::cmd_validate(validate, std::cout, std::cerr);
        if (*batch_cmd) {
            batch.terminal = ::isatty(::fileno(stdout)) == 1;
            clshade::install_interrupt_handlers();
            const int status = clshade::cmd_batch(batch, std::cout, std::cerr);
            clshade::throw_if_interrupted();  // after the last output and the report
            return status;
        }
    } catch (const clshade::Interrupted& e) {
        // The temporary being written is gone; batch has written its report and said what is
        // left. End the way the signal would have ended us (a shell's status 128 + N).
        if (*render_cmd && !finished)
            std::cerr << "clshade: " << e.what() << ": " << render.output
                      << " was not written (no partial file is left)\n";
        else if (*render_cmd)
            std::cerr << "clshade: " << e.what() << " after " << render.output << " was written\n";
        std::cerr.flush();
        std::cout.flush();
        clshade::die_of_signal(e.signal());
    } catch (const clshade::InputError& e) {
        std::cerr << "clshade: error: " << e.what() << "\n";
        return 2;
    } catch (const clshade::NoDeviceError& e) {
        std::cerr << "clshade: error: " << e.what() << "\n";
        return 2;
    } catch (const std::bad_alloc&) {
        std::cerr << "clshade: error: out of memory\n";
        return 3;
    } catch (const std::exception& e) {
        std::cerr << "clshade: internal error: " << e.what() << "\n";
        return 3;
    }
    return 2;
}
