// The frame's render targets: the G-buffer (88 bytes per pixel, as
// Tessera's GBuffer) in one framebuffer object, and the lit beauty in
// another.
//
//   target                   format                bytes  Tessera's planes
//   depth                    DEPTH_COMPONENT32F    4      depth (reversed Z)
//   0 position_view_depth    RGBA32F               16     position, view_depth
//   1 normal_shininess       RGBA32F               16     normal, shininess
//   2 ka_ke_r                RGBA32F               16     ka, ke.r
//   3 kd_ke_g                RGBA32F               16     kd, ke.g
//   4 ks_ke_b                RGBA32F               16     ks, ke.b
//   5 visibility             R32UI                 4      visibility
//   beauty                   RGBA32F                      the Phong image
#pragma once

#include <array>

#include <GL/glcorearb.h>

#include <tessera/error.h>

namespace tessera::llvmpipe {

inline constexpr int kGBufferColourTargets = 6;

class FrameTargets {
 public:
  // Allocates every target at width x height.
  static Expected<FrameTargets> create(int width, int height);
  FrameTargets() = default;
  ~FrameTargets();
  FrameTargets(FrameTargets&& o) noexcept { *this = static_cast<FrameTargets&&>(o); }
  FrameTargets& operator=(FrameTargets&& o) noexcept;
  FrameTargets(const FrameTargets&) = delete;
  FrameTargets& operator=(const FrameTargets&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  GLuint gbufferFramebuffer() const { return gbuffer_fbo_; }
  GLuint beautyFramebuffer() const { return beauty_fbo_; }
  GLuint colourTexture(int i) const { return colour_[size_t(i)]; }

 private:
  int width_ = 0, height_ = 0;
  GLuint gbuffer_fbo_ = 0, beauty_fbo_ = 0, depth_ = 0, beauty_ = 0;
  std::array<GLuint, kGBufferColourTargets> colour_{};
};

}  // namespace tessera::llvmpipe
