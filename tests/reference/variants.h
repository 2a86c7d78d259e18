// The shading variants other than per-pixel Phong (docs/shading-model.md,
// section 5): Gouraud (the sum at each vertex, with the vertex's normal and
// position and the untextured coefficients; a double-sided material's
// vertices lit again with -n for its back face), flat (the sum once per
// triangle at its centroid with the face normal, negated for a visible back
// face) and the toon outlines (a covered pixel is painted black when a
// neighbour within |dx| + |dy| <= w is background, or is farther by more than
// t_depth * max(z, 1e-6), or, not nearer, has dot(n_P, n_Q) < t_normal).
#pragma once

#include <vector>

#include "camera_rays.h"
#include "lighting.h"

namespace reference {

struct VertexColours {
  D3 front[3], back[3];
  bool unsure = false;
};
VertexColours gouraudColours(const tessera::Scene& scene, const RefTriangle& tri,
                             const RefCamera& cam, const LightRig& rig, const LightingOptions& o);

struct FlatColour {
  D3 front, back;
  bool unsure = false;
};
FlatColour flatColour(const tessera::Scene& scene, const RefTriangle& tri, const RefCamera& cam,
                      const LightRig& rig, const LightingOptions& o);

struct OutlineInput {
  bool covered, ambiguous;
  double z;
  D3 n;
};
struct OutlineOptions {
  int width = 1;
  double depth = 0.05, normal = 0.5;
};
// For every pixel: 1 paint black, 0 leave; unsure[p] set where the decision
// rests on a neighbour whose coverage is ambiguous or on a test within
// rounding of its threshold.
std::vector<char> toonOutlines(const std::vector<OutlineInput>& px, int width, int height,
                               const OutlineOptions& o, std::vector<char>& unsure);

}  // namespace reference
