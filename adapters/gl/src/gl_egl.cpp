// The EGL backend of gl_context.h, with no window system:
//   1. EGL_EXT_platform_device: every device, hardware ones first (a GPU when there is
//      one), Mesa's software device (EGL_MESA_device_software) last;
//   2. EGL_MESA_platform_surfaceless between the two (Mesa's usual headless path).
// The first display that initialises and gives a 4.5 core context wins; the context is
// made current without a surface (EGL_KHR_surfaceless_context).
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/format.h>

#include <cstring>
#include <string>
#include <vector>

#include "gl/gl_context.h"

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>
#endif

namespace render {

namespace {

#if defined(__SANITIZE_ADDRESS__)
// AddressSanitizer builds only. Mesa's DRI driver (swrast_dri.so, dlopened by
// libEGL_mesa) keeps allocations for the life of the process and is dlclosed by
// eglTerminate; LeakSanitizer then sees blocks from an unmapped module, which
// tests/lsan.supp cannot name, and fails the process. Marking the loaded drivers
// RTLD_NODELETE keeps them mapped, so the suppressions apply. Release builds never do this.
void keepDriversLoadedForLeakCheck() {
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void*) {
        const char* name = info->dlpi_name;
        if (name && std::strstr(name, "_dri.so"))
          if (void* h = dlopen(name, RTLD_LAZY | RTLD_NOLOAD | RTLD_NODELETE)) dlclose(h);
        return 0;
      },
      nullptr);
}
#else
void keepDriversLoadedForLeakCheck() {}
#endif

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default:
      return fmt::format("EGL error 0x{:x}", e);
  }
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

struct Candidate {
  EGLenum platform;
  void* nativeDisplay;
  std::string what;
};

class EglContext final : public GlContext {
 public:
  explicit EglContext(EGLDisplay display, EGLContext context, const std::string& what)
      : display_(display), context_(context) {
    makeCurrent();
    initialise(
        GlBackend::Egl,
        [](const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); }, what);
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  void makeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw GlContextError("egl: eglMakeCurrent without a surface failed: " +
                           eglErrorName(eglGetError()));
  }

 private:
  EGLDisplay display_;
  EGLContext context_;
};

// Tries one display; returns the context or throws GlContextError saying why not.
std::unique_ptr<GlContext> tryDisplay(const Candidate& c) {
  auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) throw GlContextError(c.what + ": no eglGetPlatformDisplayEXT");
  EGLDisplay display = getPlatformDisplay(c.platform, c.nativeDisplay, nullptr);
  if (display == EGL_NO_DISPLAY)
    throw GlContextError(c.what + ": no display (" + eglErrorName(eglGetError()) + ")");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor))
    throw GlContextError(c.what + ": eglInitialize failed (" + eglErrorName(eglGetError()) + ")");
  keepDriversLoadedForLeakCheck();
  auto fail = [&](const std::string& why) {
    const std::string msg = c.what + ": " + why + " (" + eglErrorName(eglGetError()) + ")";
    eglTerminate(display);
    return GlContextError(msg);
  };
  const char* exts = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(exts, "EGL_KHR_surfaceless_context"))
    throw fail("no EGL_KHR_surfaceless_context");
  if (!eglBindAPI(EGL_OPENGL_API)) throw fail("desktop OpenGL is not offered (eglBindAPI)");
  EGLConfig config = nullptr;
  if (!hasExtension(exts, "EGL_KHR_no_config_context")) {
    const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(display, want, &config, 1, &n) || n < 1) throw fail("no OpenGL config");
  }
  const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            4,
                            EGL_CONTEXT_MINOR_VERSION,
                            5,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
  EGLContext ctx = eglCreateContext(display, config, EGL_NO_CONTEXT, attribs);
  if (ctx == EGL_NO_CONTEXT) throw fail("eglCreateContext refused OpenGL 4.5 core");
  return std::make_unique<EglContext>(display, ctx,
                                      fmt::format("{}, EGL {}.{}", c.what, major, minor));
}

}  // namespace

std::unique_ptr<GlContext> createEglContext() {
  const char* clientExts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!clientExts)
    throw GlContextError(
        "egl: no client extensions (EGL 1.5 or EGL_EXT_client_extensions is needed; "
        "is libegl-mesa0 installed?); try --gl osmesa");
  std::vector<Candidate> hardware, software;
  if (hasExtension(clientExts, "EGL_EXT_platform_device")) {
    auto queryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    auto queryDeviceString = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
        eglGetProcAddress("eglQueryDeviceStringEXT"));
    EGLint n = 0;
    if (queryDevices && queryDevices(0, nullptr, &n) && n > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<size_t>(n));
      queryDevices(n, devices.data(), &n);
      for (EGLint k = 0; k < n; ++k) {
        const char* dext =
            queryDeviceString ? queryDeviceString(devices[size_t(k)], EGL_EXTENSIONS) : nullptr;
        const bool sw = hasExtension(dext, "EGL_MESA_device_software");
        Candidate c{EGL_PLATFORM_DEVICE_EXT, devices[size_t(k)],
                    fmt::format("EGL device {}{}", k, sw ? " (software)" : "")};
        (sw ? software : hardware).push_back(c);
      }
    }
  }
  std::vector<Candidate> order = hardware;
  if (hasExtension(clientExts, "EGL_MESA_platform_surfaceless"))
    order.push_back(
        {EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "EGL surfaceless platform"});
  order.insert(order.end(), software.begin(), software.end());
  if (order.empty())
    throw GlContextError(
        "egl: neither EGL_EXT_platform_device nor EGL_MESA_platform_surfaceless is "
        "offered (client extensions: " +
        std::string(clientExts) + "); try --gl osmesa");
  std::string failures;
  for (const Candidate& c : order) {
    try {
      return tryDisplay(c);
    } catch (const GlContextError& e) {
      failures += std::string(failures.empty() ? "" : "; ") + e.what();
    }
  }
  throw GlContextError("egl: no OpenGL 4.5 core context: " + failures + "; try --gl osmesa");
}

}  // namespace render
