// GLSL programs assembled from pieces (the embedded files of shaders/ and generated
// defines), with compile errors reported against the piece and line they point at.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "gl/gl_api.h"

namespace render {

// One part of a shader's source; `name` is what error messages call it.
struct ShaderPiece {
  std::string name;
  std::string text;
};

// A shader did not compile or a program did not link. what() holds the driver's log,
// each message followed by the source line it names ("preview.frag:42: <line>").
struct GlShaderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Source of one stage: "#version 450 core", then the pieces in order. Log line numbers
// are mapped back to the pieces by annotateShaderLog.
std::string assembleShader(const std::vector<ShaderPiece>& pieces);

// Rewrites a driver log (Mesa "k:line(col): error: ...", NVIDIA "k(line) : error ...")
// with the named piece and its source line under each message.
std::string annotateShaderLog(const std::string& log, const std::vector<ShaderPiece>& pieces);

// Compiles and links a vertex + fragment program; `label` names it in errors
// ("technique mdf"). The context must be current. Throws GlShaderError.
GLuint buildProgram(const GlApi& gl, const std::string& label,
                    const std::vector<ShaderPiece>& vertex,
                    const std::vector<ShaderPiece>& fragment);

}  // namespace render
