// clshade — typed, validated reads out of a parsed JSON document (scene files, batch manifests).
// Every failure is an InputError naming the file and the key path (`lights[2].raduis`), so a typo
// never silently renders something else (SPEC §2, §5).
#pragma once

#include <initializer_list>
#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

namespace clshade {

// "a string", "an array", ... for error messages.
const char* json_type_name(const nlohmann::json& j);
// `parent.key` (or `key` at the top level) and `parent[i]`.
std::string key_path(const std::string& parent, const std::string& key);
std::string index_path(const std::string& parent, size_t i);
// A number as error messages show it (4 significant digits).
std::string fmt_number(double x);

class JsonReader {
public:
    using json = nlohmann::json;
    explicit JsonReader(std::string file) : file_(std::move(file)) {}
    const std::string& file() const { return file_; }

    [[noreturn]] void fail(const std::string& place, const std::string& what) const;

    void expect_object(const json& j, const std::string& place) const;
    // Unknown keys are errors: a typo never silently does something else.
    void only_keys(const json& j, const std::string& place,
                   std::initializer_list<const char*> allowed) const;
    // expect_object + only_keys.
    void object(const json& j, const std::string& place,
                std::initializer_list<const char*> allowed) const;
    const json& required(const json& obj, const std::string& place, const char* key) const;
    static const json* optional(const json& obj, const char* key);

    double number(const json& j, const std::string& place) const;  // finite, within ±FLT_MAX
    int integer(const json& j, const std::string& place, long long lo, long long hi) const;
    std::string string(const json& j, const std::string& place) const;
    std::string non_empty_string(const json& j, const std::string& place) const;
    bool boolean(const json& j, const std::string& place) const;
    glm::dvec3 vec3(const json& j, const std::string& place) const;
    glm::dvec3 direction(const json& j, const std::string& place) const;  // non-zero vec3
    // A number (grey) or an RGB triple, each >= 0 (SPEC §2).
    glm::dvec3 colour(const json& j, const std::string& place) const;
    double positive(const json& j, const std::string& place) const;
    // A file named by the document: resolved against the document's folder; it must exist.
    std::string existing_file(const json& j, const std::string& place) const;

private:
    std::string file_;
};

}  // namespace clshade
