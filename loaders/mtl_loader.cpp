// clshade — Wavefront MTL material libraries.
//
// Numbers are parsed here, strictly and with line numbers: tinyobjloader's LoadMtl (2.0.0rc10)
// reads a malformed number as 0, starts every material at Kd 0 / illum 0 rather than the SPEC §3.1
// defaults, and reports no line numbers. Texture statements (SPEC §3.6) are read here too:
// tinyobjloader's ParseTextureNameAndOption accepts every option silently, and clshade must say
// which ones it does not apply (docs/textures.md).
#include "loaders/mtl_loader.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>

#include "common/errors.h"
#include "loaders/text_lines.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;

std::string resolve_against(const fs::path& folder, const std::string& name) {
    fs::path p(name);
    if (p.is_absolute()) return p.lexically_normal().string();
    return (folder / p).lexically_normal().string();
}

class MtlParser {
public:
    MtlParser(const std::string& path, std::vector<std::string>& warnings)
        : path_(path), folder_(fs::path(path).parent_path()), warnings_(warnings) {}

    std::vector<Material> parse(const std::string& content) {
        text::reject_binary(path_, content);
        for (const text::Line& line : text::split_lines(content)) parse_line(line);
        finish_material();
        return std::move(materials_);
    }

private:
    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_, "line " + std::to_string(line), what);
    }
    void warn(size_t line, const std::string& what) {
        warnings_.push_back(path_ + ": line " + std::to_string(line) + ": " + what);
    }

    double number(size_t line, const std::string& key, const std::string& tok) const {
        double v = 0.0;
        if (!text::parse_double(tok, v)) fail(line, key + ": '" + tok + "' is not a number");
        if (!std::isfinite(v)) fail(line, key + ": " + tok + " is not finite");
        // Materials hold floats: a larger number would become infinite (found by fuzz/).
        if (std::abs(v) > std::numeric_limits<float>::max())
            fail(line, key + ": " + tok + " is beyond the float range");
        return v;
    }

    // `Kx r [g b]`: one number is grey; colours must be >= 0.
    glm::vec3 colour(size_t line, const std::string& key, const std::vector<std::string>& t) const {
        if (t.size() != 2 && t.size() != 4)
            fail(line, key + ": expected 1 or 3 numbers, got " + std::to_string(t.size() - 1));
        glm::dvec3 c(0.0);
        for (int i = 0; i < 3; ++i) {
            c[i] = number(line, key, t[t.size() == 2 ? 1 : 1 + i]);
            if (c[i] < 0.0)
                fail(line, key + ": negative colour component " + t[t.size() == 2 ? 1 : 1 + i]);
        }
        return glm::vec3(c);
    }

    double single(size_t line, const std::string& key, const std::vector<std::string>& t) const {
        if (t.size() != 2)
            fail(line, key + ": expected 1 number, got " + std::to_string(t.size() - 1));
        return number(line, key, t[1]);
    }

    // Statements that set a value need a current material.
    bool need_material(size_t line, const std::string& key) {
        if (current_) return true;
        if (!warned_orphan_) warn(line, "'" + key + "' before any newmtl is ignored");
        warned_orphan_ = true;
        return false;
    }

    void finish_material() {
        if (!current_) return;
        Material& m = *current_;
        if (m.illum < 0 || m.illum > 2)
            warn(current_line_, "material '" + m.name + "': illum " + std::to_string(m.illum) +
                                    " is not supported; shaded as illum 2 (SPEC 3.2)");
        if (names_.insert(m.name).second) {
            materials_.push_back(m);
        } else {
            warn(current_line_,
                 "material '" + m.name + "' is defined twice; the first one is used");
        }
        current_.reset();
    }

    // A map the material cannot use: a warning now, an error under --strict (scene loader).
    void texture_problem(size_t line, const std::string& what) {
        warn(line, what);
        current_->texture_problems.push_back({path_, "line " + std::to_string(line), what});
    }

    // `map_Kd [-s u [v [w]]] [-o u [v [w]]] [-clamp on|off] [-bm f] file name`: the options
    // clshade applies. Any other option (-blendu, -mm, -t, -texres, -imfchan, -type, -cc, ...)
    // or a malformed one: the map is ignored, with a warning naming the line.
    void texture(size_t line, const std::string& key, const std::string& text, TextureMap& out) {
        const std::string args = text::rest_after_keyword(text);
        TextureMap m;
        size_t at = 0;
        auto next_token = [&](size_t& begin) {
            while (at < args.size() && text::is_blank(args[at])) ++at;
            begin = at;
            while (at < args.size() && !text::is_blank(args[at])) ++at;
            return args.substr(begin, at - begin);
        };
        auto peek_number = [&](double& v) {
            const size_t save = at;
            size_t b;
            const std::string tok = next_token(b);
            if (!tok.empty() && text::parse_double(tok, v) && std::isfinite(v)) return true;
            at = save;
            return false;
        };
        std::string name;
        for (;;) {
            const size_t save = at;
            size_t begin;
            const std::string tok = next_token(begin);
            if (tok.empty()) break;
            if (tok[0] != '-' || tok.size() < 2 ||
                std::isdigit(static_cast<unsigned char>(tok[1])) || tok[1] == '.') {
                at = save;
                while (at < args.size() && text::is_blank(args[at])) ++at;
                name = args.substr(at);  // the rest of the line: names may hold spaces
                break;
            }
            if (tok == "-s" || tok == "-o") {
                double v[3] = {0, 0, 0};
                int n = 0;
                while (n < 3 && peek_number(v[n])) ++n;
                if (n == 0) {
                    texture_problem(line,
                                    key + ": option " + tok + " needs 1 to 3 numbers; map ignored");
                    return;
                }
                if (tok == "-s")
                    m.scale = glm::vec2(static_cast<float>(v[0]),
                                        n > 1 ? static_cast<float>(v[1]) : 1.0f);
                else
                    m.offset = glm::vec2(static_cast<float>(v[0]), static_cast<float>(v[1]));
            } else if (tok == "-clamp") {
                size_t b;
                const std::string v = next_token(b);
                if (v != "on" && v != "off") {
                    texture_problem(line,
                                    key + ": -clamp takes on or off, got '" + v + "'; map ignored");
                    return;
                }
                m.clamp = v == "on";
            } else if (tok == "-bm") {
                double v = 0;
                if (!peek_number(v)) {
                    texture_problem(line, key + ": -bm needs a number; map ignored");
                    return;
                }
                m.bm = static_cast<float>(v);
            } else {
                std::string shown = tok.size() > 32 ? tok.substr(0, 32) + "..." : tok;
                texture_problem(
                    line,
                    key + ": option " + shown +
                        " is not supported (clshade applies -s, -o, -clamp, -bm); map ignored");
                return;
            }
        }
        while (!name.empty() && text::is_blank(name.back())) name.pop_back();
        if (name.empty()) {
            warn(line, key + " without a file name is ignored");
            return;
        }
        m.path = resolve_against(folder_, name);
        m.line = line;
        m.mtl = path_;
        out = m;
    }

    void parse_line(const text::Line& line) {
        const std::vector<std::string> t = text::tokens(line.text);
        if (t.empty() || t[0][0] == '#') return;
        const std::string& key = t[0];
        const size_t n = line.number;

        if (key == "newmtl") {
            finish_material();
            std::string name = text::rest_after_keyword(line.text);
            // Blender writes `newmtl ` (no name) for an unnamed material, and `usemtl ` to use it;
            // Blender, assimp and tinyobjloader load it as the material named "".
            if (name.empty())
                warn(n,
                     "newmtl without a name: an unnamed material (`usemtl` with no name selects "
                     "it)");
            current_ = Material{};
            current_->name = name;
            current_line_ = n;
            has_d_ = false;
            return;
        }
        // Numeric statements may end in a comment: `Kd 0.8 0.8 0.8 # grey`.
        std::vector<std::string> t_numeric = t;
        for (size_t i = 1; i < t_numeric.size(); ++i)
            if (t_numeric[i][0] == '#') {
                t_numeric.resize(i);
                break;
            }
        const bool is_colour =
            key == "Ka" || key == "Kd" || key == "Ks" || key == "Ke" || key == "Tf";
        if (is_colour && t.size() >= 2 && (t[1] == "spectral" || t[1] == "xyz")) {
            warn(n, key + " " + t[1] + " colours are not supported; statement ignored");
            return;
        }
        if (is_colour) {
            glm::vec3 c = colour(n, key, t_numeric);
            if (!need_material(n, key)) return;
            if (key == "Ka")
                current_->Ka = c;
            else if (key == "Kd")
                current_->Kd = c;
            else if (key == "Ks")
                current_->Ks = c;
            else if (key == "Ke")
                current_->Ke = c;
            return;  // Tf: validated, not used
        }
        if (key == "Ns") {
            double v = single(n, key, t_numeric);
            if (v < 0.0) fail(n, "Ns: negative exponent " + t[1]);
            if (need_material(n, key)) current_->Ns = static_cast<float>(v);
            return;
        }
        if (key == "Ni" || key == "sharpness") {
            single(n, key, t_numeric);
            return;
        }
        if (key == "d" || key == "Tr") {
            // `d -halo 0.5` carries an option before the value.
            std::vector<std::string> v = t_numeric;
            if (key == "d" && v.size() == 3 && v[1] == "-halo") v.erase(v.begin() + 1);
            double x = single(n, key, v);
            if (x < 0.0 || x > 1.0) fail(n, key + ": " + v[1] + " is outside [0, 1]");
            if (!need_material(n, key)) return;
            if (key == "d") {
                current_->d = static_cast<float>(x);
                has_d_ = true;
            } else if (!has_d_) {
                current_->d = static_cast<float>(1.0 - x);  // Tr = 1 - d; d wins if both are given
            }
            return;
        }
        if (key == "illum") {
            if (t_numeric.size() != 2)
                fail(n, "illum: expected 1 integer, got " + std::to_string(t_numeric.size() - 1));
            long long v = 0;
            if (!text::parse_int(t_numeric[1], v) || v < -1000000 || v > 1000000)
                fail(n, "illum: '" + t_numeric[1] + "' is not an illumination model number");
            if (need_material(n, key)) current_->illum = static_cast<int>(v);
            return;
        }
        if (key == "map_Ka" || key == "map_Kd" || key == "map_Ks" || key == "map_Ns" ||
            key == "map_d" || key == "map_bump" || key == "map_Bump" || key == "bump" ||
            key == "norm" || key == "map_norm") {
            if (!need_material(n, key)) return;
            TextureMap& slot = key == "map_Ka"                      ? current_->map_Ka
                               : key == "map_Kd"                    ? current_->map_Kd
                               : key == "map_Ks"                    ? current_->map_Ks
                               : key == "map_Ns"                    ? current_->map_Ns
                               : key == "map_d"                     ? current_->map_d
                               : key == "norm" || key == "map_norm" ? current_->map_norm
                                                                    : current_->map_bump;
            texture(n, key, line.text, slot);
            return;
        }
        // Anything else (disp, decal, refl, PBR extensions, ...) is not used by clshade.
    }

    std::string path_;
    fs::path folder_;
    std::vector<std::string>& warnings_;
    std::vector<Material> materials_;
    std::set<std::string> names_;
    std::optional<Material> current_;
    size_t current_line_ = 0;
    bool has_d_ = false;
    bool warned_orphan_ = false;
};

}  // namespace

std::vector<Material> load_mtl(const std::string& path, std::vector<std::string>& warnings) {
    const std::string content = text::read_file(path, "MTL file");
    return MtlParser(path, warnings).parse(content);
}

MtlFile parse_mtl(const std::string& path) {
    MtlFile f;
    f.path = path;
    f.materials = load_mtl(path, f.warnings);
    return f;
}

}  // namespace clshade
