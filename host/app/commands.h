// clshade — the subcommands of SPEC §5, callable from main() and from tests.
// Each returns the process exit status; errors are thrown (InputError -> 2, see main.cpp).
#pragma once

#include <iosfwd>
#include <string>

namespace clshade {

struct CommonOptions {
    int width = 0, height = 0;  // 0: the scene's own
    int device = -1;            // -1: PoCL's CPU device (the first CPU device)
    bool strict = false;        // --strict: missing textures, unsupported map options: exit 2
};

struct RenderOptions : CommonOptions {
    std::string scene, output;
    bool aov = false;
    float exposure = 0.0f;
};

struct ValidateOptions : CommonOptions {
    std::string scene;
    bool json = false;
    std::string report_dir;
    double rel_tol = 1e-3;
};

int cmd_devices(std::ostream& out, bool json);
int cmd_render(const RenderOptions& o, std::ostream& out, std::ostream& err);
int cmd_info(const std::string& scene, bool json, std::ostream& out, std::ostream& err,
             bool strict = false);
int cmd_validate(const ValidateOptions& o, std::ostream& out, std::ostream& err);

}  // namespace clshade
