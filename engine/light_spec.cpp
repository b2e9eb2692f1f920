#include "engine/light_spec.h"

#include "engine/log.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lc {
namespace {

glm::vec3 parse_vec3(const std::string& key, const std::string& value) {
    glm::vec3 v;
    char c1 = 0, c2 = 0;
    std::istringstream in(value);
    if (!(in >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || !in.eof() ||
        !std::isfinite(v.x + v.y + v.z))
        throw std::invalid_argument(cat("light: ", key, "=", value, " must be three finite numbers x,y,z"));
    return v;
}

float parse_float(const std::string& key, const std::string& value) {
    std::istringstream in(value);
    float f = 0.0f;
    if (!(in >> f) || !in.eof() || !std::isfinite(f))
        throw std::invalid_argument(cat("light: ", key, "=", value, " must be a finite number"));
    return f;
}

}  // namespace

Light parse_light_spec(std::string_view spec) {
    std::istringstream in{std::string(spec)};
    std::string type;
    in >> type;
    Light l;
    if (type == "directional" || type == "dir" || type == "sun") l.type = LightType::Directional;
    else if (type == "point") l.type = LightType::Point;
    else if (type == "spot") l.type = LightType::Spot;
    else throw std::invalid_argument(cat("light: unknown type '", type, "' (directional, point or spot)"));
    l.name = cat("cli-", type);
    bool has_intensity = false;
    std::string pair;
    while (in >> pair) {
        const auto eq = pair.find('=');
        if (eq == std::string::npos) throw std::invalid_argument(cat("light: '", pair, "' is not key=value"));
        const std::string key = pair.substr(0, eq), value = pair.substr(eq + 1);
        if (key == "pos") l.position = parse_vec3(key, value);
        else if (key == "dir") {
            const glm::vec3 d = parse_vec3(key, value);
            if (!(glm::length(d) > 0.0f)) throw std::invalid_argument("light: dir must not be zero");
            l.direction = glm::normalize(d);
        } else if (key == "color") l.color = glm::max(parse_vec3(key, value), 0.0f);
        else if (key == "intensity") { l.intensity = parse_float(key, value); has_intensity = true; }
        else if (key == "range") l.range = std::max(parse_float(key, value), 0.0f);
        else if (key == "cone") l.outer_cone = glm::radians(glm::clamp(parse_float(key, value), 0.1f, 90.0f));
        else if (key == "inner") l.inner_cone = glm::radians(glm::clamp(parse_float(key, value), 0.0f, 90.0f));
        else throw std::invalid_argument(cat("light: unknown key '", key, "' (pos, dir, color, intensity, range, cone, inner)"));
    }
    if (!has_intensity) l.intensity = l.type == LightType::Directional ? 3.0f : 10.0f;
    if (l.intensity < 0.0f) throw std::invalid_argument("light: intensity must be >= 0");
    l.inner_cone = std::min(l.inner_cone, l.outer_cone);
    return l;
}

Light default_sun() {
    Light sun;
    sun.name = "default-sun";
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(0.35f, -1.0f, 0.2f));
    sun.color = glm::vec3(1.0f, 0.96f, 0.9f);
    sun.intensity = 3.0f;
    return sun;
}

}  // namespace lc
