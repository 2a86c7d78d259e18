#include "gbuffer/frame_geometry.h"

#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <tessera/gbuffer.h>

namespace tessera {

namespace {

// Sizes v to n, or empties it when the frame does not use it, keeping its
// capacity: a frame that reuses the last frame's arrays touches no new
// memory (at 250k triangles, page faults on ~35 MB of fresh arrays in 4 KiB
// pages cost more than the transform itself). The stage writes every
// element: a LargeArray's new elements are left unset, not zero-filled.
template <class T> void sizeFor(LargeArray<T>& v, bool used, size_t n) {
  if (used) {
    v.resizeForOverwrite(n);
  } else {
    v.clear();
  }
}
template <class T> void sizeFor(std::vector<T>& v, bool used, size_t n) {
  if (used) {
    v.resize(n);
  } else {
    v.clear();
  }
}

}  // namespace

Expected<FrameGeometry> buildFrameGeometry(const Scene& scene, const FrameCamera& camera) {
  FrameGeometry g;
  if (Status s = buildFrameGeometry(scene, camera, g); !s) return s.error();
  return g;
}

Status buildFrameGeometry(const Scene& scene, const FrameCamera& camera, FrameGeometry& g) {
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

  g.materials = scene.materials;
  g.textures = scene.textures;
  g.material_textures.assign(g.materials.size(), MaterialTextures{});
  g.has_masked = false;
  bool textured = false;
  for (size_t m = 0; m < g.materials.size(); ++m) {
    const Material& mat = g.materials[m];
    MaterialTextures& t = g.material_textures[m];
    t.base_color = makeTextureSlot(mat.base_color_texture, g.textures);
    t.metallic_roughness = makeTextureSlot(mat.metallic_roughness_texture, g.textures);
    t.emissive = makeTextureSlot(mat.emissive_texture, g.textures);
    t.normal = makeTextureSlot(mat.normal_texture, g.textures);
    t.textured = t.base_color.texture || t.metallic_roughness.texture || t.emissive.texture ||
                 t.normal.texture;
    t.masked = mat.alpha_mode == AlphaMode::Mask;
    textured = textured || t.textured;
  }
  bool colored = false, tangents = false;
  for (const MeshInstance& inst : scene.instances) {
    const Mesh& mesh = scene.meshes[inst.mesh];
    colored = colored || !mesh.colors.empty();
    tangents = tangents || !mesh.tangents.empty();
    g.has_masked = g.has_masked || g.material_textures[mesh.material].masked;
  }
  // A masked material tests base-colour alpha, which may come from a texture
  // (texcoords) or from vertex colours.
  const bool texcoords = textured || g.has_masked;
  g.world_to_clip = glm::dmat4(camera.view_to_clip) * glm::dmat4(camera.world_to_view);
  const size_t vertex_count = first_vertex.back(), prim_count = first_prim.back();
  sizeFor(g.clip, true, vertex_count);
  sizeFor(g.world_position, true, vertex_count);
  sizeFor(g.world_normal, true, vertex_count);
  sizeFor(g.vertex_material, true, vertex_count);
  sizeFor(g.texcoord0, texcoords, vertex_count);
  sizeFor(g.texcoord1, texcoords, vertex_count);
  sizeFor(g.color, colored, vertex_count);
  sizeFor(g.world_tangent, tangents, vertex_count);
  sizeFor(g.vertices, true, 3 * prim_count);
  sizeFor(g.material, true, prim_count);
  // The lighting stage refills these when Gouraud shading is asked for.
  g.vertex_colour_front.clear();
  g.vertex_colour_back.clear();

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
                        if (texcoords) {
                          for (size_t v = r.begin(); v != r.end(); ++v) {
                            g.texcoord0[v0 + v] =
                                v < mesh.texcoords.size() ? mesh.texcoords[v] : Vec2(0.0f);
                            g.texcoord1[v0 + v] =
                                v < mesh.texcoords1.size() ? mesh.texcoords1[v] : Vec2(0.0f);
                          }
                        }
                        if (colored) {
                          for (size_t v = r.begin(); v != r.end(); ++v)
                            g.color[v0 + v] = v < mesh.colors.size() ? mesh.colors[v] : Vec4(1.0f);
                        }
                        if (tangents) {
                          // Tangents are directions on the surface: they move
                          // with m itself (normals with its inverse transpose).
                          // A mirroring matrix flips the bitangent's side.
                          const float sign = mirrored ? -1.0f : 1.0f;
                          for (size_t v = r.begin(); v != r.end(); ++v) {
                            Vec4 t(1.0f, 0.0f, 0.0f, 1.0f);
                            if (v < mesh.tangents.size()) {
                              const Vec3 d = Mat3(m) * Vec3(mesh.tangents[v]);
                              const float len = glm::length(d);
                              t = len > 0.0f && std::isfinite(len)
                                      ? Vec4(d / len, mesh.tangents[v].w * sign)
                                      : Vec4(1.0f, 0.0f, 0.0f, sign);
                            }
                            g.world_tangent[v0 + v] = t;
                          }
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
  return {};
}

}  // namespace tessera
