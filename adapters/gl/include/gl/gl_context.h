// A headless OpenGL 4.5 core context for the preview (mdfbake preview), behind one
// interface with two backends:
//
//   osmesa  Mesa's off-screen library (OSMesaCreateContextAttribs, core profile 4.5).
//           Mesa 25.1 removed it; configure with -DMDF_WITH_OSMESA=OFF there.
//   egl     EGL without a window: a device from EGL_EXT_platform_device (a GPU first,
//           then Mesa's software device) or EGL_MESA_platform_surfaceless; the context is
//           made current with no surface (EGL_KHR_surfaceless_context).
//
// Neither gives a default framebuffer worth drawing into: callers render into their own
// framebuffer objects. On machines without a GPU both run on llvmpipe.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "gl/gl_api.h"

namespace render {

enum class GlBackend { Auto, OSMesa, Egl };

std::string_view glBackendName(GlBackend b);  // "auto", "osmesa", "egl"
std::optional<GlBackend> parseGlBackend(std::string_view name);
bool glBackendCompiled(GlBackend b);          // Auto: true
std::vector<GlBackend> compiledGlBackends();  // in the order auto tries them

// No context could be made: what() names the backend(s) tried, why each failed and what
// to try instead.
struct GlContextError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  GlBackend backend() const { return backend_; }
  // The entry points, valid while this context is current (it is after creation).
  const GlApi& gl() const { return gl_; }
  // "llvmpipe (LLVM 15.0.6, 256 bits); 4.5 (Core Profile) Mesa 22.3.6", and for EGL the
  // device or platform used.
  const std::string& description() const { return description_; }
  virtual void makeCurrent() = 0;

 protected:
  GlContext() = default;
  // Loads gl_ through getProc and checks the version (throws GlContextError).
  void initialise(GlBackend backend, const std::function<void*(const char*)>& getProc,
                  const std::string& where);

 private:
  GlBackend backend_ = GlBackend::Auto;
  GlApi gl_;
  std::string description_;
};

// Creates a context and makes it current on the calling thread. Auto tries EGL, then
// OSMesa, and reports both failures if neither works. Throws GlContextError.
std::unique_ptr<GlContext> createGlContext(GlBackend backend);

// The backends (declared here, defined in gl_osmesa.cpp / gl_egl.cpp when compiled in).
std::unique_ptr<GlContext> createOsmesaContext();
std::unique_ptr<GlContext> createEglContext();

}  // namespace render
