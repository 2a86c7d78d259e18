#include "gpu_scene.h"

#include <algorithm>
#include <utility>

#include "gl_program.h"

namespace tessera::llvmpipe {
namespace {

// gbuffer/surface_coefficients.h's mapping without textures or vertex colours.
SurfaceCoefficients untexturedCoefficients(const Material& m) {
  const PhongCoefficients c = mapMetallicRoughness(Vec3(m.base_color), m.metallic, m.roughness);
  const uint8_t fixed = m.phong_fixed;
  SurfaceCoefficients out;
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
  std::swap(batches_, o.batches_);
  std::swap(materials_, o.materials_);
  std::swap(instance_buffer_, o.instance_buffer_);
  std::swap(material_buffer_, o.material_buffer_);
  std::swap(triangles_, o.triangles_);
  std::swap(bytes_, o.bytes_);
  return *this;
}

GpuScene::~GpuScene() {
  if (instance_buffer_) glDeleteBuffers(1, &instance_buffer_);
  if (material_buffer_) glDeleteBuffers(1, &material_buffer_);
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

  // Batches in order of first appearance; instances keep the scene's order
  // within a batch (the primitive ids follow the scene's instance order).
  struct Key {
    uint32_t mesh;
    bool mirrored;
    bool operator==(const Key&) const = default;
  };
  std::vector<Key> keys;
  std::vector<std::vector<GpuInstance>> batch_instances;
  uint64_t triangles = 0;
  for (const MeshInstance& inst : scene.instances) {
    if (inst.mesh >= scene.meshes.size())
      return makeError(ErrorKind::Scene, "an instance names mesh " + std::to_string(inst.mesh) +
                                             " of " + std::to_string(scene.meshes.size()));
    const Mesh& mesh = scene.meshes[inst.mesh];
    if (mesh.material >= scene.materials.size())
      return makeError(ErrorKind::Scene, "mesh '" + mesh.name + "' names a missing material");
    const Mat3 linear(inst.object_to_world);
    const Key key{inst.mesh, glm::determinant(linear) < 0.0f};
    size_t b = size_t(std::find(keys.begin(), keys.end(), key) - keys.begin());
    if (b == keys.size()) {
      keys.push_back(key);
      batch_instances.emplace_back();
    }
    GpuInstance g;
    g.object_to_world = inst.object_to_world;
    g.normal_to_world = Mat4(glm::transpose(glm::inverse(linear)));
    g.primitive_base[0] = uint32_t(triangles);
    triangles += mesh.triangleCount();
    batch_instances[b].push_back(g);
  }
  gpu.triangles_ = triangles;
  std::vector<GpuInstance> instances;
  for (size_t b = 0; b < keys.size(); ++b) {
    const uint32_t m = scene.meshes[keys[b].mesh].material;
    const Material& material = scene.materials[m];
    GpuBatch batch;
    batch.mesh = keys[b].mesh;
    batch.mirrored = keys[b].mirrored;
    batch.first_instance = uint32_t(instances.size());
    batch.instance_count = uint32_t(batch_instances[b].size());
    batch.double_sided = material.double_sided;
    batch.material = m;
    instances.insert(instances.end(), batch_instances[b].begin(), batch_instances[b].end());
    gpu.batches_.push_back(batch);
  }
  static_assert(sizeof(GpuInstance) == 144, "shaders.h's Instance is two mat4 and a uvec4");
  glCreateBuffers(1, &gpu.instance_buffer_);
  const size_t bytes = instances.size() * sizeof(GpuInstance);
  // A zero-sized store is an error: one instance's worth stands in.
  static const GpuInstance kNone{};
  glNamedBufferStorage(gpu.instance_buffer_, GLsizeiptr(bytes ? bytes : sizeof(GpuInstance)),
                       bytes ? static_cast<const void*>(instances.data()) : &kNone, 0);
  gpu.bytes_ += bytes;
  std::vector<GpuMaterial> materials;
  for (const Material& material : scene.materials) {
    const SurfaceCoefficients c = untexturedCoefficients(material);
    gpu.materials_.push_back(c);
    materials.push_back(GpuMaterial{{c.ka.x, c.ka.y, c.ka.z, c.ke.x},
                                    {c.kd.x, c.kd.y, c.kd.z, c.ke.y},
                                    {c.ks.x, c.ks.y, c.ks.z, c.ke.z},
                                    {c.shininess, 0.0f, 0.0f, 0.0f}});
  }
  static_assert(sizeof(GpuMaterial) == 64, "shaders.h's Material is four vec4");
  glCreateBuffers(1, &gpu.material_buffer_);
  static const GpuMaterial kNoMaterials{};
  glNamedBufferStorage(gpu.material_buffer_,
                       GLsizeiptr(materials.empty() ? sizeof(GpuMaterial)
                                                    : materials.size() * sizeof(GpuMaterial)),
                       materials.empty() ? static_cast<const void*>(&kNoMaterials) : materials.data(), 0);
  if (Status s = glStatus("uploading the instances"); !s) return s.error();
  if (textured) warnings.push_back("textures are not sampled: their materials' constants are drawn");
  if (coloured) warnings.push_back("vertex colours are not drawn");
  if (alpha) warnings.push_back("alpha mask and blend are drawn opaque");
  if (!scene.animations.empty()) warnings.push_back("animations are not posed: the bind pose is drawn");
  return gpu;
}

}  // namespace tessera::llvmpipe
