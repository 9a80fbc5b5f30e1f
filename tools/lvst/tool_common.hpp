#pragma once
// Small helpers the subcommands share: progress, parsing of compound option values.
#include <memory>
#include <string>

#include <glm/vec2.hpp>

#include <lvst/runtime/progress.hpp>

namespace lvst::tool {

// A progress sink on stderr that honours --quiet.
std::unique_ptr<Progress> make_progress();

// "WxH" (e.g. "512x256") or a single "N" meaning NxN. Throws InputError naming `option`.
glm::ivec2 parse_size(const std::string& text, const std::string& option);
// "A,B" as two floats (e.g. "45,90"). Throws InputError naming `option`.
glm::vec2 parse_pair(const std::string& text, const std::string& option);
// "BOTTOM:TOP" heights. Throws InputError naming `option`.
glm::vec2 parse_range(const std::string& text, const std::string& option);

}  // namespace lvst::tool
