// An OpenGL 4.5 core context on Mesa's llvmpipe with no window: EGL's
// surfaceless platform (EGL_MESA_platform_surfaceless), a context made
// without a config (EGL_KHR_no_config_context) and current without a
// surface, so every frame renders into framebuffer objects.
#pragma once

#include <memory>
#include <string>

#include <tessera/error.h>

namespace tessera::llvmpipe {

class GlContext {
 public:
  // Asks Mesa for llvmpipe on `threads` rasterizer threads (LIBGL_ALWAYS_SOFTWARE,
  // GALLIUM_DRIVER, LP_NUM_THREADS, unless already set), then makes the
  // context current on this thread. An error when the driver is not llvmpipe:
  // this program is a yardstick for that driver only.
  static Expected<std::unique_ptr<GlContext>> create(int threads);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const std::string& renderer() const { return renderer_; }  // GL_RENDERER
  const std::string& version() const { return version_; }    // GL_VERSION

 private:
  GlContext() = default;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string renderer_, version_;
};

}  // namespace tessera::llvmpipe
