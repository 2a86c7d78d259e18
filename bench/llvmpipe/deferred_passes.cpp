#include "deferred_passes.h"

#include <cstring>
#include <limits>
#include <utility>

#include <glm/gtc/type_ptr.hpp>

#include "gl_program.h"
#include "shaders.h"

namespace tessera::llvmpipe {

DeferredPasses& DeferredPasses::operator=(DeferredPasses&& o) noexcept {
  std::swap(gbuffer_program_, o.gbuffer_program_);
  std::swap(lighting_program_, o.lighting_program_);
  std::swap(empty_vertex_array_, o.empty_vertex_array_);
  std::swap(light_buffer_, o.light_buffer_);
  std::swap(g_, o.g_);
  std::swap(l_, o.l_);
  std::swap(light_count_, o.light_count_);
  std::swap(ambient_, o.ambient_);
  std::swap(readback_, o.readback_);
  return *this;
}

DeferredPasses::~DeferredPasses() {
  if (gbuffer_program_) glDeleteProgram(gbuffer_program_);
  if (lighting_program_) glDeleteProgram(lighting_program_);
  if (empty_vertex_array_) glDeleteVertexArrays(1, &empty_vertex_array_);
  if (light_buffer_) glDeleteBuffers(1, &light_buffer_);
}

Expected<DeferredPasses> DeferredPasses::create() {
  DeferredPasses p;
  Expected<GLuint> g = linkProgram(kGBufferVertexShader, kGBufferFragmentShader, "G-buffer");
  if (!g) return g.error();
  p.gbuffer_program_ = *g;
  Expected<GLuint> l = linkProgram(kFullScreenVertexShader, kLightingFragmentShader, "lighting");
  if (!l) return l.error();
  p.lighting_program_ = *l;

  const GLuint gp = p.gbuffer_program_, lp = p.lighting_program_;
  p.g_.instance_base = glGetUniformLocation(gp, "u_instance_base");
  p.g_.world_to_clip = glGetUniformLocation(gp, "u_world_to_clip");
  p.g_.eye = glGetUniformLocation(gp, "u_eye");
  p.g_.forward = glGetUniformLocation(gp, "u_forward");
  p.g_.material = glGetUniformLocation(gp, "u_material");
  p.l_.ambient = glGetUniformLocation(lp, "u_ambient");
  p.l_.eye = glGetUniformLocation(lp, "u_eye");
  p.l_.forward = glGetUniformLocation(lp, "u_forward");
  p.l_.orthographic = glGetUniformLocation(lp, "u_orthographic");
  p.l_.light_count = glGetUniformLocation(lp, "u_light_count");
  glCreateVertexArrays(1, &p.empty_vertex_array_);
  glCreateBuffers(1, &p.light_buffer_);
  // Tessera's clip space: reversed Z in [0, 1] (<tessera/frame_camera.h>).
  glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
  if (Status s = glStatus("creating the programs"); !s) return s.error();
  return p;
}

Status DeferredPasses::uploadLights(const GpuLightSet& lights) {
  static_assert(sizeof(GpuLight) == 96, "shaders.h's Light is six vec4");
  light_count_ = int(lights.lights.size());
  ambient_ = lights.ambient;
  // A zero-sized buffer store is an error: one light's worth stands in.
  const size_t bytes = lights.lights.size() * sizeof(GpuLight);
  static const GpuLight kNone{};
  glNamedBufferData(light_buffer_, GLsizeiptr(bytes ? bytes : sizeof(GpuLight)),
                    bytes ? static_cast<const void*>(lights.lights.data()) : &kNone, GL_STATIC_DRAW);
  return glStatus("uploading the lights");
}

void DeferredPasses::gbufferPass(const GpuScene& scene, const FrameCamera& camera,
                                 const FrameTargets& targets) {
  const GLuint fbo = targets.gbufferFramebuffer();
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, targets.width(), targets.height());
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_GREATER);
  glDepthMask(GL_TRUE);
  // Tessera's empty values: view depth +inf, visibility kNoPrimitive.
  const float inf = std::numeric_limits<float>::infinity();
  const float position_empty[4] = {0.0f, 0.0f, 0.0f, inf};
  const GLuint no_primitive[4] = {0xFFFFFFFFu, 0, 0, 0};
  glClearNamedFramebufferfv(fbo, GL_COLOR, 0, position_empty);
  const GLuint zero_u[4] = {0, 0, 0, 0};
  glClearNamedFramebufferuiv(fbo, GL_COLOR, 1, zero_u);
  glClearNamedFramebufferuiv(fbo, GL_COLOR, 2, no_primitive);
  const float far_depth = 0.0f;
  glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &far_depth);

  glUseProgram(gbuffer_program_);
  glUniformMatrix4fv(g_.world_to_clip, 1, GL_FALSE, glm::value_ptr(camera.world_to_clip));
  glUniform3fv(g_.eye, 1, glm::value_ptr(camera.eye));
  glUniform3fv(g_.forward, 1, glm::value_ptr(camera.forward));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, scene.instanceBuffer());
  for (const GpuBatch& b : scene.batches()) {
    const GpuMesh& mesh = scene.meshes()[b.mesh];
    if (mesh.index_count == 0) continue;
    if (b.double_sided) {
      glDisable(GL_CULL_FACE);
    } else {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    }
    // A mirroring transform reverses the winding; the front side stays the
    // one that was counter-clockwise in object space (docs/shading-model.md 4).
    glFrontFace(b.mirrored ? GL_CW : GL_CCW);
    glUniform1i(g_.instance_base, GLint(b.first_instance));
    glUniform1ui(g_.material, GLuint(b.material));
    glBindVertexArray(mesh.vertex_array);
    glDrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr,
                            GLsizei(b.instance_count));
  }
}

void DeferredPasses::lightingPass(const GpuScene& scene, const FrameCamera& camera,
                                  const FrameTargets& targets) {
  glBindFramebuffer(GL_FRAMEBUFFER, targets.beautyFramebuffer());
  glViewport(0, 0, targets.width(), targets.height());
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glUseProgram(lighting_program_);
  for (int i = 0; i < kGBufferColourTargets; ++i) glBindTextureUnit(GLuint(i), targets.colourTexture(i));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, light_buffer_);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, scene.materialBuffer());
  glUniform3fv(l_.ambient, 1, glm::value_ptr(ambient_));
  glUniform3fv(l_.eye, 1, glm::value_ptr(camera.eye));
  glUniform3fv(l_.forward, 1, glm::value_ptr(camera.forward));
  glUniform1i(l_.orthographic, camera.camera.projection == ProjectionType::Orthographic);
  glUniform1i(l_.light_count, light_count_);
  glBindVertexArray(empty_vertex_array_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

Status DeferredPasses::readBeauty(const FrameTargets& targets, RgbaImage& image) {
  const int w = targets.width(), h = targets.height();
  readback_.resize(size_t(w) * size_t(h) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glNamedFramebufferReadBuffer(targets.beautyFramebuffer(), GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, targets.beautyFramebuffer());
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, readback_.data());
  if (Status s = glStatus("reading the beauty back"); !s) return s;
  image.resizeUninitialized(w, h);
  for (int y = 0; y < h; ++y) {
    const float* src = &readback_[size_t(h - 1 - y) * size_t(w) * 4];
    const size_t row = size_t(y) * size_t(w);
    float *r = &image.r[row], *g = &image.g[row], *b = &image.b[row], *a = &image.a[row];
    for (int x = 0; x < w; ++x) {
      r[x] = src[4 * x];
      g[x] = src[4 * x + 1];
      b[x] = src[4 * x + 2];
      a[x] = src[4 * x + 3];
    }
  }
  return {};
}

}  // namespace tessera::llvmpipe

namespace tessera::llvmpipe {

Status DeferredPasses::readGBufferAovs(const GpuScene& scene, const FrameTargets& targets,
                                       GBuffer& gb) {
  const int w = targets.width(), h = targets.height();
  const size_t n = size_t(w) * size_t(h);
  gb.width = w;
  gb.height = h;
  readback_.resize(n * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  // Target 2: visibility (where the material is kNoMaterial).
  std::vector<uint32_t> visibility(n);
  glGetTextureImage(targets.colourTexture(2), 0, GL_RED_INTEGER, GL_UNSIGNED_INT,
                    GLsizei(n * sizeof(uint32_t)), visibility.data());
  if (Status s = glStatus("reading the visibility back"); !s) return s;
  gb.visibility.assign(n, kNoPrimitive);
  gb.material.assign(n, kNoMaterial);
  gb.material_coefficients = scene.materials();
  // Target 0: position + view depth, 1: normal's bits + material (the
  // readback's floats hold the integers' bits).
  for (int target : {0, 1}) {
    glGetTextureImage(targets.colourTexture(target), 0, target == 0 ? GL_RGBA : GL_RGBA_INTEGER,
                      target == 0 ? GL_FLOAT : GL_UNSIGNED_INT,
                      GLsizei(readback_.size() * sizeof(float)), readback_.data());
    if (Status s = glStatus("reading the G-buffer back"); !s) return s;
    Plane3& p = target == 0 ? gb.position : gb.normal;
    p.resize(n, 0.0f);
    if (target == 0) gb.view_depth.assign(n, 0.0f);
    for (int y = 0; y < h; ++y) {
      const size_t gl_row = size_t(h - 1 - y) * size_t(w);
      const float* src = &readback_[gl_row * 4];
      for (int x = 0; x < w; ++x) {
        const size_t i = size_t(y) * size_t(w) + size_t(x);
        p.set(i, Vec3(src[4 * x], src[4 * x + 1], src[4 * x + 2]));
        if (target == 0) gb.view_depth[i] = src[4 * x + 3];
        if (target == 1) {
          gb.visibility[i] = visibility[gl_row + size_t(x)];
          if (isCovered(gb.visibility[i])) std::memcpy(&gb.material[i], &src[4 * x + 3], 4);
        }
      }
    }
  }
  return {};
}

}  // namespace tessera::llvmpipe
