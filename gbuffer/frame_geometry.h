// The vertex stage: every instanced vertex transformed once per frame to
// world and clip space, and the frame's primitive table.
//
// A primitive id is a triangle's index in this table; the G-buffer stores it
// per pixel, and the resolve, flat and Gouraud passes use it to reach the
// triangle's vertices and material.
#pragma once

#include <cstdint>
#include <vector>

#include "core/error.h"
#include "core/frame_camera.h"
#include "core/material.h"
#include "core/math.h"
#include "core/scene.h"

namespace tessera {

struct FrameGeometry {
  // Per vertex (all instances, concatenated in instance order).
  std::vector<Vec4> clip;            // reversed-Z clip space (core/frame_camera.h)
  std::vector<Vec3> world_position;
  std::vector<Vec3> world_normal;    // unit
  std::vector<uint32_t> vertex_material;  // the material of the vertex's mesh
  // Per primitive (all instances, in instance then triangle order: the draw order).
  std::vector<uint32_t> vertices;    // 3 per primitive, counter-clockwise front faces
  std::vector<uint32_t> material;    // index into materials
  std::vector<Material> materials;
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

}  // namespace tessera
