#include "light_options.hpp"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include <lvst/io/image_file.hpp>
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

ShEnvironment environment_from_file(const std::filesystem::path& file) {
    std::string ext = file.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    ShEnvironment env;
    if (ext == ".json") {
        std::ifstream in(file, std::ios::binary);
        if (!in) throw InputError(file, "cannot be opened");
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded()) throw InputError(file, "not JSON");
        const auto fail = [&](const std::string& why) { throw InputError(file, why); };
        if (!j.is_object() || !j.contains("sh") || !j["sh"].is_array() || j["sh"].size() != 9)
            fail("expected {\"sh\": [nine [r, g, b] coefficients]}");
        for (std::size_t k = 0; k < 9; ++k) {
            const nlohmann::json& c = j["sh"][k];
            if (!c.is_array() || c.size() != 3)
                fail("sh[" + std::to_string(k) + "] is not [r, g, b]");
            for (std::size_t i = 0; i < 3; ++i) {
                if (!c[i].is_number() || !std::isfinite(c[i].get<double>()) ||
                    std::fabs(c[i].get<double>()) > 1e4)
                    fail("sh[" + std::to_string(k) + "][" + std::to_string(i) +
                         "] is not a number within 1e4");
                env.coefficients[k][int(i)] = c[i].get<float>();
            }
        }
        return env;
    }
    const RgbImage map = read_image(file);
    for (const float v : map.rgb)
        if (v < 0.f) throw InputError(file, "holds negative radiance");
    env = sh_project_latlong(map);
    for (const glm::vec3& c : env.coefficients)
        for (int i = 0; i < 3; ++i)
            if (!(std::fabs(c[i]) <= 1e4f))
                throw InputError(file, "its radiance projects beyond 1e4");
    return env;
}

std::optional<ShEnvironment> environment_option(const std::string& path, float intensity,
                                                bool sky) {
    if (path.empty()) return std::nullopt;
    if (sky) throw InputError("--environment, --sky: give one of them");
    ShEnvironment env = environment_from_file(path);
    for (glm::vec3& c : env.coefficients) c *= intensity;
    return env;
}

Lighting added_lighting(const LightSource& key, const std::vector<LightSource>& added,
                        glm::vec3 ambient, bool sky,
                        const std::optional<ShEnvironment>& environment) {
    Lighting lighting;
    lighting.lights = {key};
    lighting.lights.insert(lighting.lights.end(), added.begin(), added.end());
    if (environment) {
        lighting.environment = environment;
    } else if (sky) {
        lighting.environment = sky_environment(ambient);
    } else {
        lighting.ambient = ambient;
    }
    return lighting;
}

}  // namespace lvst::tool
