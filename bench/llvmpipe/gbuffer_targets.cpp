#include "gbuffer_targets.h"

#include <string>
#include <utility>

#include "gl_program.h"

namespace tessera::llvmpipe {
namespace {

GLuint texture(GLenum format, int width, int height) {
  GLuint t = 0;
  glCreateTextures(GL_TEXTURE_2D, 1, &t);
  glTextureStorage2D(t, 1, format, width, height);
  // texelFetch ignores filtering, but an integer texture with a mipmapped
  // minification filter is incomplete.
  glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

}  // namespace

FrameTargets& FrameTargets::operator=(FrameTargets&& o) noexcept {
  std::swap(width_, o.width_);
  std::swap(height_, o.height_);
  std::swap(gbuffer_fbo_, o.gbuffer_fbo_);
  std::swap(beauty_fbo_, o.beauty_fbo_);
  std::swap(depth_, o.depth_);
  std::swap(beauty_, o.beauty_);
  std::swap(colour_, o.colour_);
  return *this;
}

FrameTargets::~FrameTargets() {
  if (gbuffer_fbo_) glDeleteFramebuffers(1, &gbuffer_fbo_);
  if (beauty_fbo_) glDeleteFramebuffers(1, &beauty_fbo_);
  if (depth_) glDeleteTextures(1, &depth_);
  if (beauty_) glDeleteTextures(1, &beauty_);
  for (GLuint t : colour_)
    if (t) glDeleteTextures(1, &t);
}

Expected<FrameTargets> FrameTargets::create(int width, int height) {
  FrameTargets f;
  f.width_ = width;
  f.height_ = height;
  constexpr GLenum kFormats[kGBufferColourTargets] = {GL_RGBA32F, GL_RGBA32UI, GL_R32UI};
  glCreateFramebuffers(1, &f.gbuffer_fbo_);
  GLenum draw_buffers[kGBufferColourTargets];
  for (int i = 0; i < kGBufferColourTargets; ++i) {
    f.colour_[size_t(i)] = texture(kFormats[i], width, height);
    glNamedFramebufferTexture(f.gbuffer_fbo_, GLenum(GL_COLOR_ATTACHMENT0 + i), f.colour_[size_t(i)], 0);
    draw_buffers[i] = GLenum(GL_COLOR_ATTACHMENT0 + i);
  }
  f.depth_ = texture(GL_DEPTH_COMPONENT32F, width, height);
  glNamedFramebufferTexture(f.gbuffer_fbo_, GL_DEPTH_ATTACHMENT, f.depth_, 0);
  glNamedFramebufferDrawBuffers(f.gbuffer_fbo_, kGBufferColourTargets, draw_buffers);

  glCreateFramebuffers(1, &f.beauty_fbo_);
  f.beauty_ = texture(GL_RGBA32F, width, height);
  glNamedFramebufferTexture(f.beauty_fbo_, GL_COLOR_ATTACHMENT0, f.beauty_, 0);
  glNamedFramebufferDrawBuffer(f.beauty_fbo_, GL_COLOR_ATTACHMENT0);
  glNamedFramebufferReadBuffer(f.beauty_fbo_, GL_COLOR_ATTACHMENT0);

  for (GLuint fbo : {f.gbuffer_fbo_, f.beauty_fbo_}) {
    const GLenum status = glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      return makeError(ErrorKind::Resource,
                       "OpenGL: a " + std::to_string(width) + "x" + std::to_string(height) +
                           " framebuffer is incomplete (" + std::to_string(status) + ")");
  }
  if (Status s = glStatus("allocating the render targets"); !s) return s.error();
  return f;
}

}  // namespace tessera::llvmpipe
