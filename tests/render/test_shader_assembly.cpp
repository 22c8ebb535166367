// Shader assembly: code the scene does not use is not compiled in, and a compile error
// is reported against the piece and line it names, with that line.
#include <gtest/gtest.h>

#include "gl/gl_program.h"
#include "gl/shader_sources.h"
#include "gl_test_support.h"

namespace {

TEST(ShaderAssembly, LeavesOutWhatTheSceneDoesNotUse) {
  auto ctx = render::createGlContext(render::GlBackend::Auto);
  render::PreviewSetup s = testgl::sphereSetup(16);
  render::PreviewRenderer plain(*ctx, s);
  const std::string src = plain.fragmentSource(render::Technique::Mdf);
  EXPECT_EQ(src.find("#define MDF_HAS_NORMAL_MAP"), std::string::npos);
  EXPECT_EQ(src.find("#define MDF_HAS_ENVIRONMENT"), std::string::npos);
  EXPECT_EQ(src.find("uniform sampler2D uLut"), std::string::npos);  // lut.glsl not included

  const render::FloatImage nmap = testgl::bumpNormalMap(8);
  s.normalMap = &nmap;
  render::PreviewRenderer mapped(*ctx, s);
  EXPECT_NE(mapped.fragmentSource(render::Technique::Mdf).find("#define MDF_HAS_NORMAL_MAP"),
            std::string::npos);
  EXPECT_THROW(mapped.prepare(render::Technique::LutMdf), std::invalid_argument);  // no LUT given
}

TEST(ShaderAssembly, CompileErrorsNameThePieceAndShowTheLine) {
  auto ctx = render::createGlContext(render::GlBackend::Auto);
  const std::vector<render::ShaderPiece> vs = {
      {"ok.vert",
       "layout(location = 0) in vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n"}};
  const std::vector<render::ShaderPiece> fs = {
      {"<defines>", "#define X 1\n"},
      {"broken.frag", "out vec4 c;\nvoid main() {\n  c = vec4(undefinedThing, 1.0);\n}\n"}};
  try {
    render::buildProgram(ctx->gl(), "test program", vs, fs);
    FAIL() << "a broken shader compiled";
  } catch (const render::GlShaderError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("test program"), std::string::npos) << msg;
    EXPECT_NE(msg.find("broken.frag:3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("c = vec4(undefinedThing, 1.0);"), std::string::npos) << msg;
  }
}

TEST(ShaderAssembly, EmbedsEveryShader) {
  for (const char* name :
       {"mdf.glsl", "lut.glsl", "preview.vert", "preview.frag", "gouraud.vert", "gouraud.frag"})
    EXPECT_FALSE(render::shaderSource(name).empty()) << name;
  EXPECT_THROW(render::shaderSource("missing.frag"), std::logic_error);
}

}  // namespace
