#pragma once
// The lights `lvst render` and `lvst view` add to their key light: `--add-light
// dir|point:X,Y,Z:R,G,B` (up to kMaxLights - 1 of them) and `--sky`, the built-in SH sky in
// place of the constant ambient (docs/model.md, Lights and environment).
#include <string>
#include <vector>

#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/lighting.hpp>

namespace lvst::tool {

// One --add-light: dir:X,Y,Z (world direction toward it) or point:X,Y,Z (world position), then
// :R,G,B, its radiance (point: intensity), each in [0, 1000]. Throws InputError naming the
// option and the text.
LightSource parse_light(const std::string& text);

// Every --add-light parsed, at most kMaxLights - 1 of them (the key light is the first).
std::vector<LightSource> parse_added_lights(const std::vector<std::string>& texts);

// The built-in sky of --sky: a blue sky over a dark ground, its zenith `zenith` (the ambient
// it stands in for).
ShEnvironment sky_environment(glm::vec3 zenith);

// The key light, the added lights and, with `sky`, sky_environment(ambient), else the constant
// `ambient` from above.
Lighting added_lighting(const LightSource& key, const std::vector<LightSource>& added,
                        glm::vec3 ambient, bool sky);

}  // namespace lvst::tool
