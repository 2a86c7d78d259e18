// The scene's triangles in world space, in draw order (instance by instance,
// triangle by triangle), with their vertex attributes: positions by the
// instance matrix, normals by its inverse transpose (unit), and the winding
// reversed when the matrix mirrors (negative determinant), so the front
// side stays the front side.
#pragma once

#include <vector>

#include <tessera/scene.h>

#include "ref_math.h"

namespace reference {

struct RefVertex {
  D3 p, n;  // world position, unit world normal
  D2 uv[2] = {D2(0.0), D2(0.0)};  // TEXCOORD_0, TEXCOORD_1 (0 when absent)
  D4 color{1.0};  // COLOR_0 (1 when absent)
};

struct RefTriangle {
  RefVertex v[3];  // counter-clockwise seen from the front
  uint32_t material = 0;
  bool colored = false;  // the mesh has COLOR_0
  D3 centre;       // bounding sphere, to skip rays that cannot hit
  double radius = 0;
};

std::vector<RefTriangle> worldTriangles(const tessera::Scene& scene);

}  // namespace reference
