#include "loaders/lights/light.h"

#include <nlohmann/json.hpp>

#include "loaders/json_reader.h"

namespace clshade {

namespace {

template <size_t I = 0>
Light read_as(const std::string& type, const JsonReader& r, const nlohmann::json& j,
              const std::string& at) {
    if constexpr (I < std::variant_size_v<LightParams>) {
        using T = std::variant_alternative_t<I, LightParams>;
        if (type == T::kType) return Light(T::read(r, j, at));
        return read_as<I + 1>(type, r, j, at);
    } else {
        r.fail(key_path(at, "type"),
               "unknown light type \"" + type + "\" (expected " + light_type_list() + ")");
    }
}

template <size_t... I>
std::string type_list(std::index_sequence<I...>) {
    const char* names[] = {std::variant_alternative_t<I, LightParams>::kType...};
    std::string s;
    for (size_t i = 0; i < sizeof...(I); ++i)
        s += (i == 0 ? "" : i + 1 == sizeof...(I) ? " or " : ", ") + std::string(names[i]);
    return s;
}

}  // namespace

const char* Light::type_name() const {
    return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kType; }, params);
}

LightBounds Light::bounds() const {
    return std::visit([](const auto& l) { return l.bounds(); }, params);
}

namespace {
// Whether light type T carries ShadowSettings (a type without them is never shadowed).
template <class T, class = void>
struct HasShadow : std::false_type {};
template <class T>
struct HasShadow<T, std::void_t<decltype(std::declval<const T&>().shadow)>> : std::true_type {};
}  // namespace

const ShadowSettings* Light::shadow_settings() const {
    return std::visit(
        [](const auto& l) -> const ShadowSettings* {
            if constexpr (HasShadow<std::decay_t<decltype(l)>>::value) {
                return &l.shadow;
            } else {
                return nullptr;
            }
        },
        params);
}

std::string light_type_list() {
    return type_list(std::make_index_sequence<std::variant_size_v<LightParams>>());
}

Light read_light(const JsonReader& r, const nlohmann::json& j, const std::string& at) {
    r.expect_object(j, at);
    const std::string type = r.string(r.required(j, at, "type"), key_path(at, "type"));
    return read_as(type, r, j, at);
}

}  // namespace clshade
