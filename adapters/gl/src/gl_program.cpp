#include "gl/gl_program.h"

#include <fmt/format.h>

#include <algorithm>
#include <regex>
#include <sstream>

namespace render {

std::string assembleShader(const std::vector<ShaderPiece>& pieces) {
  std::string s = "#version 450 core\n";
  for (const ShaderPiece& piece : pieces) {
    s += piece.text;
    if (!piece.text.empty() && piece.text.back() != '\n') s += '\n';
  }
  return s;
}

namespace {

// The piece and the line inside it of line `line` of the assembled source (1-based; line
// 1 is the #version line). Mesa ignores the source-string number of #line in its log, so
// the pieces are not marked: the assembled line is mapped back instead.
std::pair<const ShaderPiece*, int> locate(const std::vector<ShaderPiece>& pieces, int line) {
  int first = 2;
  for (const ShaderPiece& piece : pieces) {
    int lines = int(std::count(piece.text.begin(), piece.text.end(), '\n'));
    if (!piece.text.empty() && piece.text.back() != '\n') ++lines;
    if (line >= first && line < first + lines) return {&piece, line - first + 1};
    first += lines;
  }
  return {nullptr, line};
}

std::string sourceLine(const ShaderPiece& piece, int line) {
  std::istringstream in(piece.text);
  std::string text;
  for (int k = 1; std::getline(in, text); ++k)
    if (k == line) return text;
  return {};
}

}  // namespace

std::string annotateShaderLog(const std::string& log, const std::vector<ShaderPiece>& pieces) {
  static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\):\s*(.*)$)");
  static const std::regex nvidia(R"(^(\d+)\((\d+)\)\s*:\s*(.*)$)");
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    std::smatch m;
    int number = 0;
    std::string message;
    if (std::regex_match(line, m, mesa)) {
      number = std::stoi(m[2]);
      message = m[4];
    } else if (std::regex_match(line, m, nvidia)) {
      number = std::stoi(m[2]);
      message = m[3];
    } else {
      if (!line.empty()) out += line + "\n";
      continue;
    }
    const auto [piece, local] = locate(pieces, number);
    if (!piece) {
      out += fmt::format("<assembled>:{}: {}\n", number, message);
      continue;
    }
    out += fmt::format("{}:{}: {}\n", piece->name, local, message);
    const std::string src = sourceLine(*piece, local);
    if (!src.empty()) out += fmt::format("    {:>4} | {}\n", local, src);
  }
  return out;
}

namespace {

GLuint compileStage(const GlApi& gl, GLenum stage, const std::string& label,
                    const std::vector<ShaderPiece>& pieces) {
  const std::string source = assembleShader(pieces);
  const char* text = source.c_str();
  const GLuint shader = gl.CreateShader(stage);
  gl.ShaderSource(shader, 1, &text, nullptr);
  gl.CompileShader(shader);
  GLint ok = 0, length = 0;
  gl.GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    gl.GetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    gl.GetShaderInfoLog(shader, length, nullptr, log.data());
    gl.DeleteShader(shader);
    throw GlShaderError(fmt::format("{}: the {} shader does not compile:\n{}", label,
                                    stage == GL_VERTEX_SHADER ? "vertex" : "fragment",
                                    annotateShaderLog(log.c_str(), pieces)));
  }
  return shader;
}

}  // namespace

GLuint buildProgram(const GlApi& gl, const std::string& label,
                    const std::vector<ShaderPiece>& vertex,
                    const std::vector<ShaderPiece>& fragment) {
  const GLuint vs = compileStage(gl, GL_VERTEX_SHADER, label, vertex);
  GLuint fs = 0;
  try {
    fs = compileStage(gl, GL_FRAGMENT_SHADER, label, fragment);
  } catch (...) {
    gl.DeleteShader(vs);
    throw;
  }
  const GLuint program = gl.CreateProgram();
  gl.AttachShader(program, vs);
  gl.AttachShader(program, fs);
  gl.LinkProgram(program);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0, length = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    gl.GetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    gl.GetProgramInfoLog(program, length, nullptr, log.data());
    gl.DeleteProgram(program);
    throw GlShaderError(fmt::format("{}: the program does not link:\n{}", label, log.c_str()));
  }
  return program;
}

}  // namespace render
