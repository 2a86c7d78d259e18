// The frame's render targets: the G-buffer (40 bytes per pixel, as
// Tessera's GBuffer of an untextured frame) in one framebuffer object, and
// the lit beauty in another.
//
//   target                   format                bytes  Tessera's planes
//   depth                    DEPTH_COMPONENT32F    4      depth (reversed Z)
//   0 position_view_depth    RGBA32F               16     position, view_depth
//   1 normal_material        RGBA32UI              16     normal (its bits), material
//   2 visibility             R32UI                 4      visibility
//   beauty                   RGBA32F                      the Phong image
#pragma once

#include <array>

#include <GL/glcorearb.h>

#include <tessera/error.h>

namespace tessera::llvmpipe {

inline constexpr int kGBufferColourTargets = 3;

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
