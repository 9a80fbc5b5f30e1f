#pragma once
// The lights `lvst render` and `lvst view` add to their key light: `--add-light
// dir|point:X,Y,Z:R,G,B` (up to kMaxLights - 1 of them), and in place of the constant ambient
// `--sky`, the built-in SH sky, or `--environment FILE`, a radiance map or SH coefficients
// (docs/model.md, Lights and environment).
#include <filesystem>
#include <optional>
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

// --environment FILE in the world frame (+Z up): a .json of the nine order-2 coefficients,
// {"sh": [[r, g, b], ...]} in ShEnvironment's order, or else a latitude-longitude map of
// radiance (any picture read_image() reads: EXR or .hdr for light beyond 1) projected with
// sh_project_latlong(). Radiance is linear, each coefficient within 1e4 and the map's values
// non-negative. Throws InputError naming the file and the problem.
ShEnvironment environment_from_file(const std::filesystem::path& file);

// The help of --environment, and of --planes (render and view take both).
inline constexpr const char* kEnvironmentHelp =
    "light the environment by FILE instead of the constant ambient: a latitude-longitude "
    "radiance map (.exr, .hdr, .png, ...; row 0 up, +Z), or a .json {\"sh\": [nine [r, g, b]]} "
    "of order-2 SH coefficients in the world frame; times --intensity";
inline constexpr const char* kPlanesHelp =
    "a .gltf/.glb material: sample its KTX2 arrays on the GPU as stored (BC, ASTC, 8-bit; "
    "LVST_PLANES) instead of uploading the decoded layers as floats";

// --environment as the commands take it: none for an empty `path`, else the file's environment
// times `intensity` (which scales every light of the draw). Refused together with --sky.
std::optional<ShEnvironment> environment_option(const std::string& path, float intensity, bool sky);

// The key light, the added lights and, in place of the constant `ambient` from above,
// `environment` if given, else with `sky` sky_environment(ambient).
Lighting added_lighting(const LightSource& key, const std::vector<LightSource>& added,
                        glm::vec3 ambient, bool sky,
                        const std::optional<ShEnvironment>& environment = std::nullopt);

}  // namespace lvst::tool
