// The deferred frame on OpenGL: the G-buffer pass (every instance into the
// six targets of gbuffer_targets.h), the lighting pass (a full-screen
// triangle, shaders.h) and the beauty read back into Tessera's image type.
// Each call only queues GL work; the caller bounds it with glFinish to time it.
#pragma once

#include <GL/glcorearb.h>

#include <tessera/error.h>
#include <tessera/frame_camera.h>
#include <tessera/gbuffer.h>
#include <tessera/image.h>

#include "gbuffer_targets.h"
#include "gpu_lights.h"
#include "gpu_scene.h"

namespace tessera::llvmpipe {

class DeferredPasses {
 public:
  // Compiles and links both programs (llvmpipe compiles the machine code of
  // a shader variant at its first draw: that cost lands in the first frame).
  static Expected<DeferredPasses> create();
  DeferredPasses() = default;
  ~DeferredPasses();
  DeferredPasses(DeferredPasses&& o) noexcept { *this = static_cast<DeferredPasses&&>(o); }
  DeferredPasses& operator=(DeferredPasses&& o) noexcept;
  DeferredPasses(const DeferredPasses&) = delete;
  DeferredPasses& operator=(const DeferredPasses&) = delete;

  // The lights into a shader storage buffer.
  Status uploadLights(const GpuLightSet& lights);
  // Clears the G-buffer and draws every batch: reversed Z as Tessera's
  // (glClipControl zero-to-one, depth test GREATER, cleared to 0).
  void gbufferPass(const GpuScene& scene, const FrameCamera& camera, const FrameTargets& targets);
  void lightingPass(const GpuScene& scene, const FrameCamera& camera, const FrameTargets& targets);
  // The beauty as Tessera's RgbaImage: row 0 at the top (GL's is at the
  // bottom), A = 1 where covered, 0 with RGB 0 on the background.
  Status readBeauty(const FrameTargets& targets, RgbaImage& image);
  // The G-buffer planes the EXR's AOVs hold (view depth, position, normal,
  // and kd by way of the material), read back from the targets into
  // Tessera's GBuffer, row 0 at the top: to compare them with Tessera's own
  // (tessera render --aov).
  Status readGBufferAovs(const GpuScene& scene, const FrameTargets& targets, GBuffer& gbuffer);

 private:
  struct GBufferUniforms {
    GLint instance_base = -1, world_to_clip = -1, eye = -1, forward = -1;
    GLint material = -1;
  };
  struct LightingUniforms {
    GLint ambient = -1, eye = -1, forward = -1, orthographic = -1, light_count = -1;
  };
  GLuint gbuffer_program_ = 0, lighting_program_ = 0;
  GLuint empty_vertex_array_ = 0, light_buffer_ = 0;
  GBufferUniforms g_;
  LightingUniforms l_;
  int light_count_ = 0;
  Vec3 ambient_{0.0f};
  std::vector<float> readback_;
};

}  // namespace tessera::llvmpipe
