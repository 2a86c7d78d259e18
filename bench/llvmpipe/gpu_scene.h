// The scene on the GPU: one vertex array per mesh (position and normal
// interleaved, 24 bytes a vertex, plus 32-bit indices) and every
// instance's matrices in a shader storage buffer (GpuInstance, 144 bytes),
// drawn as one instanced draw per batch: the instances of one mesh (so of
// one material) with the same handedness, the material's index as a
// uniform. The materials' Phong coefficients are a shader storage buffer
// (GpuMaterial, as Tessera's GBuffer::material_coefficients) that the
// lighting pass indexes. They are the untextured material's, as Tessera's
// resolve computes them (the extras.phong fields, else the
// metallic-roughness mapping); textures, vertex colours and animation are
// not drawn, and a scene that has them is warned about.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <GL/glcorearb.h>

#include <tessera/error.h>
#include <tessera/gbuffer.h>
#include <tessera/scene.h>

namespace tessera::llvmpipe {

struct GpuMesh {
  GLuint vertex_array = 0, vertex_buffer = 0, index_buffer = 0;
  GLsizei index_count = 0;
};

// One instance, as the G-buffer vertex shader reads it (shaders.h).
struct GpuInstance {
  Mat4 object_to_world{1.0f};
  Mat4 normal_to_world{1.0f};  // inverse transpose of the upper 3x3
  uint32_t primitive_base[4] = {0, 0, 0, 0};  // [0]: the instance's first triangle
};

// Instances first_instance .. first_instance + instance_count - 1 of one mesh.
struct GpuBatch {
  uint32_t mesh = 0;
  uint32_t first_instance = 0, instance_count = 0;
  bool mirrored = false;      // negative determinant: the winding is reversed
  bool double_sided = false;  // false: back faces culled
  uint32_t material = 0;      // the scene's material index
};

// One material's coefficients, as the lighting shader reads them (shaders.h).
struct GpuMaterial {
  float ka_ke_r[4], kd_ke_g[4], ks_ke_b[4], shininess[4];
};

class GpuScene {
 public:
  // Uploads every mesh; warnings (one line each) for what is not drawn as
  // Tessera draws it.
  static Expected<GpuScene> upload(const Scene& scene, std::vector<std::string>& warnings);
  GpuScene() = default;
  ~GpuScene();
  GpuScene(GpuScene&& o) noexcept { *this = std::move(o); }
  GpuScene& operator=(GpuScene&& o) noexcept;
  GpuScene(const GpuScene&) = delete;
  GpuScene& operator=(const GpuScene&) = delete;

  const std::vector<GpuMesh>& meshes() const { return meshes_; }
  const std::vector<GpuBatch>& batches() const { return batches_; }
  GLuint instanceBuffer() const { return instance_buffer_; }
  GLuint materialBuffer() const { return material_buffer_; }
  // Per scene material, what the material buffer holds.
  const std::vector<SurfaceCoefficients>& materials() const { return materials_; }
  uint64_t triangles() const { return triangles_; }
  uint64_t bytes() const { return bytes_; }  // vertex and index data uploaded

 private:
  std::vector<GpuMesh> meshes_;
  std::vector<GpuBatch> batches_;
  std::vector<SurfaceCoefficients> materials_;
  GLuint instance_buffer_ = 0, material_buffer_ = 0;
  uint64_t triangles_ = 0, bytes_ = 0;
};

}  // namespace tessera::llvmpipe
