// The GLSL of shaders/, embedded into the binary at build time (cmake/EmbedShaders.cmake).
#pragma once

#include <string_view>
#include <vector>

namespace render {

// The text of shaders/<name> ("mdf.glsl", "preview.frag", ...); throws std::logic_error
// for a name that was not embedded.
std::string_view shaderSource(std::string_view name);
std::vector<std::string_view> shaderNames();

}  // namespace render
