#include "light_options.hpp"

#include <cmath>

#include <lvst/runtime/error.hpp>

#include "tool_common.hpp"

namespace lvst::tool {

LightSource parse_light(const std::string& text) {
    const std::string option = "--add-light";
    const std::size_t a = text.find(':'), b = a == std::string::npos ? a : text.find(':', a + 1);
    if (b == std::string::npos)
        throw InputError(option + " '" + text + "': expected dir|point:X,Y,Z:R,G,B");
    const std::string kind = text.substr(0, a);
    LightSource l;
    if (kind == "dir") {
        l.kind = LightKind::Directional;
    } else if (kind == "point") {
        l.kind = LightKind::Point;
    } else {
        throw InputError(option + " '" + text + "': kind must be dir or point");
    }
    l.vector = parse_triple(text.substr(a + 1, b - a - 1), option);
    l.radiance = parse_triple(text.substr(b + 1), option);
    // The range of --intensity: beyond it every lit pixel saturates, a mistyped exponent.
    for (int c = 0; c < 3; ++c)
        if (l.radiance[c] < 0.f || l.radiance[c] > 1000.f)
            throw InputError(option + " '" + text + "': the radiance must be in [0, 1000]");
    for (int c = 0; c < 3; ++c)
        if (std::fabs(l.vector[c]) > 1e6f)
            throw InputError(option + " '" + text +
                             "': the position or direction must be within 1e6");
    if (l.kind == LightKind::Directional && l.vector == glm::vec3(0.f))
        throw InputError(option + " '" + text + "': the direction must not be 0");
    return l;
}

std::vector<LightSource> parse_added_lights(const std::vector<std::string>& texts) {
    if (texts.size() + 1 > static_cast<std::size_t>(kMaxLights))
        throw InputError("--add-light: at most " + std::to_string(kMaxLights - 1) +
                         " besides the key light");
    std::vector<LightSource> lights;
    for (const std::string& text : texts) lights.push_back(parse_light(text));
    return lights;
}

ShEnvironment sky_environment(glm::vec3 zenith) {
    return sh_sky(zenith * glm::vec3(0.6f, 0.8f, 1.2f), zenith,
                  zenith * glm::vec3(0.25f, 0.22f, 0.2f));
}

Lighting added_lighting(const LightSource& key, const std::vector<LightSource>& added,
                        glm::vec3 ambient, bool sky) {
    Lighting lighting;
    lighting.lights = {key};
    lighting.lights.insert(lighting.lights.end(), added.begin(), added.end());
    if (sky) {
        lighting.environment = sky_environment(ambient);
    } else {
        lighting.ambient = ambient;
    }
    return lighting;
}

}  // namespace lvst::tool
