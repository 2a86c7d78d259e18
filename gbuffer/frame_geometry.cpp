#include "gbuffer/frame_geometry.h"

#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "gbuffer/gbuffer.h"

namespace tessera {

Expected<FrameGeometry> buildFrameGeometry(const Scene& scene, const FrameCamera& camera) {
  const size_t instance_count = scene.instances.size();
  std::vector<size_t> first_vertex(instance_count + 1, 0), first_prim(instance_count + 1, 0);
  for (size_t i = 0; i < instance_count; ++i) {
    const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
    first_vertex[i + 1] = first_vertex[i] + mesh.positions.size();
    first_prim[i + 1] = first_prim[i] + mesh.triangleCount();
  }
  if (first_prim.back() > kPrimitiveMask || first_vertex.back() > 0xFFFFFFFFu) {
    return makeError(ErrorKind::Resource,
                     "scene has " + std::to_string(first_prim.back()) +
                         " triangles after instancing; the limit is " +
                         std::to_string(kPrimitiveMask));
  }

  FrameGeometry g;
  g.materials = scene.materials;
  g.world_to_clip = glm::dmat4(camera.view_to_clip) * glm::dmat4(camera.world_to_view);
  g.clip.resize(first_vertex.back());
  g.world_position.resize(first_vertex.back());
  g.world_normal.resize(first_vertex.back());
  g.vertex_material.resize(first_vertex.back());
  g.vertices.resize(3 * first_prim.back());
  g.material.resize(first_prim.back());

  tbb::parallel_for(size_t(0), instance_count, [&](size_t i) {
    const MeshInstance& inst = scene.instances[i];
    const Mesh& mesh = scene.meshes[inst.mesh];
    const Mat4 m = inst.object_to_world;
    const Mat3 normal_matrix = glm::transpose(glm::inverse(Mat3(m)));
    const bool mirrored = glm::determinant(Mat3(m)) < 0.0f;
    const size_t v0 = first_vertex[i];
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.positions.size(), 4096),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t v = r.begin(); v != r.end(); ++v) {
                          const Vec3 p = Vec3(m * Vec4(mesh.positions[v], 1.0f));
                          g.world_position[v0 + v] = p;
                          g.clip[v0 + v] = camera.world_to_clip * Vec4(p, 1.0f);
                          const Vec3 n = normal_matrix * mesh.normals[v];
                          const float len = glm::length(n);
                          g.world_normal[v0 + v] = len > 0.0f ? n / len : Vec3(0, 0, 1);
                          g.vertex_material[v0 + v] = mesh.material;
                        }
                      });
    const size_t p0 = first_prim[i];
    const uint32_t base = uint32_t(v0);
    // In parallel too: one instance of a million triangles must not serialise the frame.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.triangleCount(), 8192),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t t = r.begin(); t != r.end(); ++t) {
                          uint32_t* out = &g.vertices[3 * (p0 + t)];
                          out[0] = base + mesh.indices[3 * t];
                          out[1] = base + mesh.indices[3 * t + (mirrored ? 2 : 1)];
                          out[2] = base + mesh.indices[3 * t + (mirrored ? 1 : 2)];
                          g.material[p0 + t] = mesh.material;
                        }
                      });
  });
  return g;
}

}  // namespace tessera
