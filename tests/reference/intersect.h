// Ray-triangle intersection: the watertight test of Woop, Benthin and Wald
// (JCGT 2013) in double. A ray through a shared edge or vertex hits at least
// one of the triangles that meet there, and a ray is never counted outside
// both. Returns the distance t and the barycentric weights of v0, v1, v2.
#pragma once

#include "camera_rays.h"
#include "world_triangles.h"

namespace reference {

struct Hit {
  double t = kInf;
  D3 w;  // weights of v[0], v[1], v[2], summing to 1
};

bool intersect(const Ray& ray, const RefTriangle& tri, Hit& hit);

// Barycentric weights of the point where the ray meets the triangle's plane
// (not limited to the triangle): for texture footprints at neighbouring pixels.
bool planeWeights(const Ray& ray, const RefTriangle& tri, D3& w);

// The unit face normal of the front side: normalize((p1 - p0) x (p2 - p0)).
D3 faceNormal(const RefTriangle& tri);

}  // namespace reference
