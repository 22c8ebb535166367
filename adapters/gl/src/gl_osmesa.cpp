// The OSMesa backend of gl_context.h: OSMesaCreateContextAttribs asking for a 4.5 core
// profile, made current on a small client-memory buffer that is never drawn into (the
// preview renders into its own framebuffer objects).
#include "gl/gl_context.h"  // GL/glcorearb.h first: see below

// GL/osmesa.h includes the legacy GL/gl.h, which defines GL_VERSION_1_1 and would hide
// glcorearb.h's 1.1 typedefs (PFNGLBINDTEXTUREPROC, ...) from gl_api.h in this file.
// glcorearb.h already declares every type osmesa.h uses, so gl.h is skipped.
#define __gl_h_
#ifndef GLAPIENTRY
#define GLAPIENTRY APIENTRY
#endif
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <vector>

namespace render {

namespace {

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           0,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           4,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           5,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_)
      throw GlContextError(
          "osmesa: OSMesaCreateContextAttribs refused an OpenGL 4.5 core profile (a Mesa "
          "build without gallium/llvmpipe offers only legacy GL); try --gl egl, or set "
          "GALLIUM_DRIVER=llvmpipe");
    buffer_.resize(size_t(kSide) * kSide);
    makeCurrent();
    initialise(
        GlBackend::OSMesa,
        [](const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); },
        "OSMesa");
  }
  ~OsmesaContext() override {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  void makeCurrent() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide))
      throw GlContextError("osmesa: OSMesaMakeCurrent failed");
  }

 private:
  static constexpr int kSide = 16;
  OSMesaContext ctx_ = nullptr;
  std::vector<uint32_t> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> createOsmesaContext() {
  return std::make_unique<OsmesaContext>();
}

}  // namespace render
