// clshade — input errors.
// Every problem with what a user hands us (scene JSON, OBJ/MTL, images, command-line values) is an
// InputError: it names the file, the place in it and what is wrong. The CLI prints it as one line
// and exits with status 2 (SPEC §5).
#pragma once

#include <stdexcept>
#include <string>

namespace clshade {

// `m` with each control character as its escape (\n \t \r, else \u00XX), so that whatever the
// user's bytes were (a light type, a path, a key quoted into a message) it prints as one line.
// InputError applies it to every message: scene_fuzzer found a light type "envg\nttrnt" that
// split one in two.
inline std::string escape_control_characters(const std::string& m) {
    std::string out;
    out.reserve(m.size());
    for (unsigned char c : m) {
        if (c >= 0x20 && c != 0x7f) {
            out += static_cast<char>(c);
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '\t') {
            out += "\\t";
        } else if (c == '\r') {
            out += "\\r";
        } else {
            static const char* hex = "0123456789abcdef";
            out += "\\u00";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

class InputError : public std::runtime_error {
public:
    // file: the path as the user named it (or resolved); place: "line 12", "lights[2].range",
    // "texel (3, 7)" — empty when the whole file is at fault.
    InputError(std::string file, std::string place, const std::string& what)
        : std::runtime_error(format(file, place, what)),
          file_(std::move(file)),
          place_(std::move(place)) {}

    const std::string& file() const { return file_; }
    const std::string& place() const { return place_; }

private:
    static std::string format(const std::string& file, const std::string& place,
                              const std::string& what) {
        std::string s = file;
        if (!place.empty()) s += (s.empty() ? "" : ": ") + place;
        if (!s.empty()) s += ": ";
        return escape_control_characters(s + what);
    }

    std::string file_, place_;
};

// An output that could not be written because nothing can be written into its folder now (the
// disk is full, the file system is read-only, no permission): a batch stops at the first one
// instead of failing every later output the same way.
class UnwritableFolderError : public InputError {
public:
    using InputError::InputError;
};

}  // namespace clshade
