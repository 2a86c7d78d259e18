#include "gl_context.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

namespace tessera::llvmpipe {
namespace {

Error eglError(const char* what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
  return makeError(ErrorKind::Resource, std::string("EGL: ") + what + " failed (" + code + ")");
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p; p = std::strstr(p + n, name)) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

}  // namespace

Expected<std::unique_ptr<GlContext>> GlContext::create(int threads) {
  // Mesa reads these when the display is initialized; a caller's own
  // choice (already in the environment) wins, except the thread count
  // asked for on the command line.
  setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
  setenv("GALLIUM_DRIVER", "llvmpipe", 0);
  if (threads > 0) setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);

  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client, "EGL_MESA_platform_surfaceless"))
    return makeError(ErrorKind::Resource, "EGL: no EGL_MESA_platform_surfaceless (is Mesa's libEGL installed?)");
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display) return makeError(ErrorKind::Resource, "EGL: no eglGetPlatformDisplayEXT");

  std::unique_ptr<GlContext> gl(new GlContext);
  EGLDisplay display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return eglError("eglGetPlatformDisplayEXT");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return eglError("eglInitialize");
  gl->display_ = display;
  if (!hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_no_config_context") ||
      !hasExtension(eglQueryString(display, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context"))
    return makeError(ErrorKind::Resource, "EGL: no EGL_KHR_no_config_context or EGL_KHR_surfaceless_context");
  if (!eglBindAPI(EGL_OPENGL_API)) return eglError("eglBindAPI(EGL_OPENGL_API)");
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) return eglError("eglCreateContext (OpenGL 4.5 core)");
  gl->context_ = context;
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context))
    return eglError("eglMakeCurrent");

  auto text = [](GLenum name) {
    const GLubyte* s = glGetString(name);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  gl->renderer_ = text(GL_RENDERER);
  gl->version_ = text(GL_VERSION);
  if (gl->renderer_.find("llvmpipe") == std::string::npos)
    return makeError(ErrorKind::Resource, "EGL: the driver is '" + gl->renderer_ + "', not llvmpipe");
  return gl;
}

GlContext::~GlContext() {
  if (!display_) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_) eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

}  // namespace tessera::llvmpipe
