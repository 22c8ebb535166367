// The two backends behind gl_context.h: each gives a 4.5 core context (on llvmpipe here),
// and a backend name that is not one is refused.
#include <gtest/gtest.h>

#include "gl_test_support.h"

namespace {

using render::GlBackend;

class GlContextTest : public ::testing::TestWithParam<GlBackend> {};

TEST_P(GlContextTest, GivesOpenGl45Core) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GetParam());
  EXPECT_EQ(ctx->backend(), GetParam());
  GLint major = 0, minor = 0, mask = 0;
  ctx->gl().GetIntegerv(GL_MAJOR_VERSION, &major);
  ctx->gl().GetIntegerv(GL_MINOR_VERSION, &minor);
  ctx->gl().GetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
  EXPECT_GE(major * 10 + minor, 45) << ctx->description();
  EXPECT_TRUE(mask & GL_CONTEXT_CORE_PROFILE_BIT) << ctx->description();
  EXPECT_NE(ctx->description().find(render::glBackendName(GetParam())), std::string::npos);
  std::printf("[context] %s\n", ctx->description().c_str());
}

INSTANTIATE_TEST_SUITE_P(Backends, GlContextTest, ::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                         [](const auto& p) { return std::string(render::glBackendName(p.param)); });

TEST(GlContext, AutoPicksACompiledBackend) {
  auto ctx = render::createGlContext(GlBackend::Auto);
  ASSERT_TRUE(ctx);
  EXPECT_NE(ctx->backend(), GlBackend::Auto);
}

TEST(GlContext, ParsesBackendNames) {
  EXPECT_EQ(render::parseGlBackend("osmesa"), GlBackend::OSMesa);
  EXPECT_EQ(render::parseGlBackend("egl"), GlBackend::Egl);
  EXPECT_EQ(render::parseGlBackend("auto"), GlBackend::Auto);
  EXPECT_FALSE(render::parseGlBackend("glx"));
}

}  // namespace
