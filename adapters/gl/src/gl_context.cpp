#include "gl/gl_context.h"

#include <fmt/format.h>

#include <cstdio>

namespace render {

void loadGlApi(GlApi& api, const std::function<void*(const char*)>& getProc,
               const char* backendName) {
#define MDF_GL_LOAD(name, NAME)                                           \
  api.name = reinterpret_cast<PFNGL##NAME##PROC>(getProc("gl" #name));    \
  if (!api.name)                                                          \
    throw GlContextError(                                                 \
        fmt::format("{}: the GL entry point gl{} is missing (the driver " \
                    "does not offer OpenGL 4.5 core)",                    \
                    backendName, #name));
  MDF_GL_FUNCTIONS(MDF_GL_LOAD)
#undef MDF_GL_LOAD
}

std::string_view glBackendName(GlBackend b) {
  switch (b) {
    case GlBackend::Auto:
      return "auto";
    case GlBackend::OSMesa:
      return "osmesa";
    case GlBackend::Egl:
      return "egl";
  }
  return "?";
}

std::optional<GlBackend> parseGlBackend(std::string_view name) {
  for (GlBackend b : {GlBackend::Auto, GlBackend::OSMesa, GlBackend::Egl})
    if (glBackendName(b) == name) return b;
  return std::nullopt;
}

bool glBackendCompiled(GlBackend b) {
  switch (b) {
    case GlBackend::Auto:
      return true;
#ifdef MDF_HAVE_OSMESA
    case GlBackend::OSMesa:
      return true;
#endif
#ifdef MDF_HAVE_EGL
    case GlBackend::Egl:
      return true;
#endif
    default:
      return false;
  }
}

std::vector<GlBackend> compiledGlBackends() {
  std::vector<GlBackend> out;
  for (GlBackend b : {GlBackend::Egl, GlBackend::OSMesa})
    if (glBackendCompiled(b)) out.push_back(b);
  return out;
}

void GlContext::initialise(GlBackend backend, const std::function<void*(const char*)>& getProc,
                           const std::string& where) {
  backend_ = backend;
  const char* name = glBackendName(backend).data();
  loadGlApi(gl_, getProc, name);
  GLint major = 0, minor = 0;
  gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
  gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
  const auto* renderer = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
  description_ = fmt::format("{}: {}; OpenGL {}{}", name, renderer ? renderer : "?",
                             version ? version : "?", where.empty() ? "" : "; " + where);
  if (major * 10 + minor < 45)
    throw GlContextError(fmt::format("{}: the context is OpenGL {}.{}, 4.5 core is needed ({})",
                                     name, major, minor, description_));
}

std::unique_ptr<GlContext> createGlContext(GlBackend backend) {
  if (backend != GlBackend::Auto) {
    if (!glBackendCompiled(backend))
      throw GlContextError(fmt::format(
          "--gl {}: this mdfbake was built without the {} backend (MDF_WITH_{}=OFF); try --gl {}",
          glBackendName(backend), glBackendName(backend),
          backend == GlBackend::OSMesa ? "OSMESA" : "EGL",
          backend == GlBackend::OSMesa ? "egl" : "osmesa"));
    return backend == GlBackend::OSMesa ? createOsmesaContext() : createEglContext();
  }
  std::string failures;
  for (GlBackend b : compiledGlBackends()) {
    try {
      return createGlContext(b);
    } catch (const GlContextError& e) {
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
    }
  }
  throw GlContextError("no OpenGL 4.5 core context: " + failures);
}

#ifndef MDF_HAVE_OSMESA
std::unique_ptr<GlContext> createOsmesaContext() {
  throw GlContextError("osmesa: not compiled in (MDF_WITH_OSMESA=OFF); try --gl egl");
}
#endif
#ifndef MDF_HAVE_EGL
std::unique_ptr<GlContext> createEglContext() {
  throw GlContextError("egl: not compiled in (MDF_WITH_EGL=OFF); try --gl osmesa");
}
#endif

}  // namespace render
