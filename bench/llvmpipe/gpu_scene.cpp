#include "gpu_scene.h"

#include <utility>

#include "gl_program.h"

namespace tessera::llvmpipe {
namespace {

struct Coefficients {
  Vec3 ka, kd, ks, ke;
  float shininess;
};

// gbuffer/surface_coefficients.h's mapping without textures or vertex colours.
Coefficients untexturedCoefficients(const Material& m) {
  const PhongCoefficients c = mapMetallicRoughness(Vec3(m.base_color), m.metallic, m.roughness);
  const uint8_t fixed = m.phong_fixed;
  Coefficients out;
  out.ka = (fixed & kPhongAmbient) ? m.ambient : c.ka;
  out.kd = (fixed & kPhongDiffuse) ? m.diffuse : c.kd;
  out.ks = (fixed & kPhongSpecular) ? m.specular : c.ks;
  out.shininess = (fixed & kPhongShininess) ? m.shininess : c.shininess;
  out.ke = m.emission;
  return out;
}

}  // namespace

GpuScene& GpuScene::operator=(GpuScene&& o) noexcept {
  std::swap(meshes_, o.meshes_);
  std::swap(draws_, o.draws_);
  std::swap(triangles_, o.triangles_);
  std::swap(bytes_, o.bytes_);
  return *this;
}

GpuScene::~GpuScene() {
  for (GpuMesh& m : meshes_) {
    glDeleteVertexArrays(1, &m.vertex_array);
    glDeleteBuffers(1, &m.vertex_buffer);
    glDeleteBuffers(1, &m.index_buffer);
  }
}

Expected<GpuScene> GpuScene::upload(const Scene& scene, std::vector<std::string>& warnings) {
  GpuScene gpu;
  bool textured = false, coloured = false, alpha = false;
  for (const Material& m : scene.materials) {
    textured |= m.textured();
    alpha |= m.alpha_mode != AlphaMode::Opaque;
  }
  std::vector<float> vertices;
  for (const Mesh& mesh : scene.meshes) {
    coloured |= !mesh.colors.empty();
    vertices.resize(mesh.positions.size() * 6);
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      const Vec3 p = mesh.positions[i];
      const Vec3 n = i < mesh.normals.size() ? mesh.normals[i] : Vec3(0.0f);
      float* v = &vertices[i * 6];
      v[0] = p.x, v[1] = p.y, v[2] = p.z, v[3] = n.x, v[4] = n.y, v[5] = n.z;
    }
    GpuMesh g;
    g.index_count = GLsizei(mesh.indices.size());
    glCreateBuffers(1, &g.vertex_buffer);
    glCreateBuffers(1, &g.index_buffer);
    // glNamedBufferStorage with no data pointer for an empty mesh: GL takes
    // a zero size as an error, so give it one float.
    const size_t vbytes = vertices.size() * sizeof(float), ibytes = mesh.indices.size() * 4;
    glNamedBufferStorage(g.vertex_buffer, GLsizeiptr(vbytes ? vbytes : 4),
                         vbytes ? vertices.data() : nullptr, 0);
    glNamedBufferStorage(g.index_buffer, GLsizeiptr(ibytes ? ibytes : 4),
                         ibytes ? mesh.indices.data() : nullptr, 0);
    gpu.bytes_ += vbytes + ibytes;
    glCreateVertexArrays(1, &g.vertex_array);
    glVertexArrayVertexBuffer(g.vertex_array, 0, g.vertex_buffer, 0, 6 * sizeof(float));
    glVertexArrayElementBuffer(g.vertex_array, g.index_buffer);
    glEnableVertexArrayAttrib(g.vertex_array, 0);
    glEnableVertexArrayAttrib(g.vertex_array, 1);
    glVertexArrayAttribFormat(g.vertex_array, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribFormat(g.vertex_array, 1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float));
    glVertexArrayAttribBinding(g.vertex_array, 0, 0);
    glVertexArrayAttribBinding(g.vertex_array, 1, 0);
    gpu.meshes_.push_back(g);
  }
  if (Status s = glStatus("uploading the meshes"); !s) return s.error();

  for (const MeshInstance& inst : scene.instances) {
    if (inst.mesh >= scene.meshes.size())
      return makeError(ErrorKind::Scene, "an instance names mesh " + std::to_string(inst.mesh) +
                                             " of " + std::to_string(scene.meshes.size()));
    const Mesh& mesh = scene.meshes[inst.mesh];
    if (mesh.material >= scene.materials.size())
      return makeError(ErrorKind::Scene, "mesh '" + mesh.name + "' names a missing material");
    const Material& material = scene.materials[mesh.material];
    const Coefficients c = untexturedCoefficients(material);
    GpuDraw d;
    d.mesh = inst.mesh;
    d.object_to_world = inst.object_to_world;
    const Mat3 linear(inst.object_to_world);
    d.normal_to_world = glm::transpose(glm::inverse(linear));
    d.mirrored = glm::determinant(linear) < 0.0f;
    d.double_sided = material.double_sided;
    d.ka = c.ka, d.kd = c.kd, d.ks = c.ks, d.ke = c.ke, d.shininess = c.shininess;
    d.primitive_base = uint32_t(gpu.triangles_);
    gpu.triangles_ += mesh.triangleCount();
    gpu.draws_.push_back(d);
  }
  if (textured) warnings.push_back("textures are not sampled: their materials' constants are drawn");
  if (coloured) warnings.push_back("vertex colours are not drawn");
  if (alpha) warnings.push_back("alpha mask and blend are drawn opaque");
  if (!scene.animations.empty()) warnings.push_back("animations are not posed: the bind pose is drawn");
  return gpu;
}

}  // namespace tessera::llvmpipe
