// The vertex stage: every instanced vertex transformed once per frame to
// world and clip space, and the frame's primitive table.
//
// A primitive id is a triangle's index in this table; the G-buffer stores it
// per pixel, and the resolve, flat and Gouraud passes use it to reach the
// triangle's vertices and material.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <tessera/error.h>
#include <tessera/frame_camera.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/scene.h>
#include "core/large_array.h"
#include "scene/texture_sampling.h"

namespace tessera {

// A material's textures as plain pointers and sampler bytes, resolved once
// per frame, so the resolve and the alpha test never look anything up.
struct MaterialTextures {
  TextureSlot base_color, metallic_roughness, emissive, normal;
  bool textured = false;  // any of them
  bool masked = false;    // alphaMode MASK: the raster walk alpha-tests its fragments
};

// The per-vertex and per-primitive arrays are LargeArrays
// (core/large_array.h): huge pages, first touched in parallel when they
// grow, never zero-filled before the vertex stage writes them.
struct FrameGeometry {
  // Per vertex (all instances, concatenated in instance order).
  LargeArray<Vec4> clip;            // reversed-Z clip space (core/frame_camera.h)
  LargeArray<Vec3> world_position;
  LargeArray<Vec3> world_normal;    // unit
  LargeArray<uint32_t> vertex_material;  // the material of the vertex's mesh
  // Filled only when some material or mesh uses them (else empty):
  std::vector<Vec2> texcoord0, texcoord1;  // (0, 0) for a mesh without the set
  LargeArray<Vec4> color;                  // COLOR_0, (1, 1, 1, 1) for a mesh without
  LargeArray<Vec4> world_tangent;          // unit xyz, w = bitangent sign (mirroring folded in)
  // Per primitive (all instances, in instance then triangle order: the draw order).
  LargeArray<uint32_t> vertices;    // 3 per primitive, counter-clockwise front faces
  LargeArray<uint32_t> material;    // index into materials
  std::vector<Material> materials;
  std::vector<MaterialTextures> material_textures;  // one per material
  std::vector<std::shared_ptr<const Texture>> textures;  // keeps the slots' pointers alive
  bool has_masked = false;  // some primitive's material is MASK
  // The camera's world-to-clip matrix in double: the clipper recomputes the
  // clip coordinates of the triangles it cuts from world_position with it,
  // since float clip coordinates of vertices 1e6 away are off by more than
  // the near plane distance.
  glm::dmat4 world_to_clip{1.0};

  // Gouraud colours per vertex, front and back side; filled by the lighting
  // stage when Gouraud shading is asked for (lighting/gouraud.h).
  std::vector<Vec3> vertex_colour_front, vertex_colour_back;

  size_t primitiveCount() const { return material.size(); }
  size_t vertexCount() const { return clip.size(); }
};

// Transforms every instance in parallel (inside the caller's task arena).
// A node matrix with negative determinant reverses the winding (glTF), so
// those triangles are stored with two vertices swapped.
// Fails (ErrorKind::Resource) when the frame has more primitives than a
// G-buffer primitive id can hold.
Expected<FrameGeometry> buildFrameGeometry(const Scene& scene, const FrameCamera& camera);

// The same into `geometry`, reusing its arrays: a renderer drawing frame
// after frame keeps one FrameGeometry (as it keeps a GBufferPass and a
// GBuffer) and allocates nothing once the scene's size is steady. On error
// `geometry` is left in an unspecified but valid state.
Status buildFrameGeometry(const Scene& scene, const FrameCamera& camera, FrameGeometry& geometry);

}  // namespace tessera
