#include "loaders/json_reader.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "common/errors.h"

namespace clshade {

namespace fs = std::filesystem;
using nlohmann::json;

const char* json_type_name(const json& j) {
    switch (j.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::boolean:
            return "a boolean";
        case json::value_t::string:
            return "a string";
        case json::value_t::array:
            return "an array";
        case json::value_t::object:
            return "an object";
        case json::value_t::binary:
            return "binary data";
        case json::value_t::discarded:
            return "nothing";
        default:
            return "a number";
    }
}

namespace {

// A key as an error message shows it: as written, or JSON-quoted with its control characters
// escaped ("ambi\nt") when it has any, so the message stays one line (SPEC §5).
std::string printable_key(const std::string& key) {
    const std::string escaped = escape_control_characters(key);
    return escaped == key ? key : "\"" + escaped + "\"";
}

}  // namespace

std::string key_path(const std::string& parent, const std::string& key) {
    const std::string k = printable_key(key);
    return parent.empty() ? k : parent + "." + k;
}

std::string index_path(const std::string& parent, size_t i) {
    return parent + "[" + std::to_string(i) + "]";
}

std::string fmt_number(double x) {
    std::ostringstream ss;
    ss.precision(4);
    ss << x;
    return ss.str();
}

void JsonReader::fail(const std::string& place, const std::string& what) const {
    throw InputError(file_, place, what);
}

void JsonReader::expect_object(const json& j, const std::string& place) const {
    if (!j.is_object()) fail(place, std::string("expected an object, got ") + json_type_name(j));
}

void JsonReader::only_keys(const json& j, const std::string& place,
                           std::initializer_list<const char*> allowed) const {
    for (auto it = j.begin(); it != j.end(); ++it) {
        bool known = false;
        for (const char* a : allowed) known = known || it.key() == a;
        if (!known) {
            std::string list;
            for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
            fail(key_path(place, it.key()), "unknown key (expected one of: " + list + ")");
        }
    }
}

void JsonReader::object(const json& j, const std::string& place,
                        std::initializer_list<const char*> allowed) const {
    expect_object(j, place);
    only_keys(j, place, allowed);
}

const json& JsonReader::required(const json& obj, const std::string& place, const char* key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(key_path(place, key), "required key is missing");
    return *it;
}

const json* JsonReader::optional(const json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

double JsonReader::number(const json& j, const std::string& place) const {
    if (!j.is_number()) fail(place, std::string("expected a number, got ") + json_type_name(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(place, "must be finite");
    // Scenes hold floats: a larger number would become infinite (found by fuzz/scene_fuzzer).
    if (std::abs(v) > std::numeric_limits<float>::max())
        fail(place,
             "must be within the float range (magnitude at most 3.4e38), got " + fmt_number(v));
    return v;
}

int JsonReader::integer(const json& j, const std::string& place, long long lo, long long hi) const {
    const double v = number(j, place);
    if (v != std::floor(v)) fail(place, "expected an integer, got " + fmt_number(v));
    if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
        fail(place, "must be from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
                        fmt_number(v));
    return static_cast<int>(v);
}

std::string JsonReader::string(const json& j, const std::string& place) const {
    if (!j.is_string()) fail(place, std::string("expected a string, got ") + json_type_name(j));
    return j.get<std::string>();
}

std::string JsonReader::non_empty_string(const json& j, const std::string& place) const {
    std::string s = string(j, place);
    if (s.empty()) fail(place, "must not be empty");
    return s;
}

bool JsonReader::boolean(const json& j, const std::string& place) const {
    if (!j.is_boolean())
        fail(place, std::string("expected true or false, got ") + json_type_name(j));
    return j.get<bool>();
}

glm::dvec3 JsonReader::vec3(const json& j, const std::string& place) const {
    if (!j.is_array() || j.size() != 3)
        fail(place,
             std::string("expected an array of 3 numbers, got ") +
                 (j.is_array() ? "an array of " + std::to_string(j.size()) : json_type_name(j)));
    return {number(j[0], index_path(place, 0)), number(j[1], index_path(place, 1)),
            number(j[2], index_path(place, 2))};
}

glm::dvec3 JsonReader::direction(const json& j, const std::string& place) const {
    const glm::dvec3 d = vec3(j, place);
    if (d == glm::dvec3(0.0)) fail(place, "a direction must not be the zero vector");
    return d;
}

glm::dvec3 JsonReader::colour(const json& j, const std::string& place) const {
    if (j.is_number()) {
        const double g = number(j, place);
        if (g < 0.0) fail(place, "must be >= 0, got " + fmt_number(g));
        return glm::dvec3(g);
    }
    if (!j.is_array())
        fail(place,
             std::string("expected a number or an array of 3 numbers, got ") + json_type_name(j));
    const glm::dvec3 c = vec3(j, place);
    for (int i = 0; i < 3; ++i)
        if (c[i] < 0.0)
            fail(index_path(place, static_cast<size_t>(i)),
                 "must be >= 0, got " + fmt_number(c[i]));
    return c;
}

double JsonReader::positive(const json& j, const std::string& place) const {
    const double v = number(j, place);
    if (!(v > 0.0)) fail(place, "must be > 0, got " + fmt_number(v));
    return v;
}

std::string JsonReader::existing_file(const json& j, const std::string& place) const {
    const std::string name = string(j, place);
    if (name.empty()) fail(place, "empty file name");
    fs::path p(name);
    if (!p.is_absolute()) p = fs::path(file_).parent_path() / p;
    const std::string resolved = p.lexically_normal().string();
    std::error_code ec;
    if (!fs::exists(resolved, ec)) fail(place, "file not found: " + resolved);
    if (!fs::is_regular_file(resolved, ec)) fail(place, "not a regular file: " + resolved);
    return resolved;
}

}  // namespace clshade
