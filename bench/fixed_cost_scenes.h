// The scenes of the lighting pass's fixed-cost benchmarks (issue 13, item
// 5), shared by bench_lighting.cpp (through the Renderer) and
// bench_kernels.cpp (the pass's parts): one light each.
//
//   field  the many-light field with one light: ~70% of the frame covered,
//          the light reaching a few percent of it
//   wall   a quad filling the whole view, one point light in front of it:
//          every pixel covered and lit
//
// (The default room, whose walls cover the whole frame too, is loaded from
// assets/default/room.gltf by bench_lighting.cpp.)
#pragma once

#include <tessera/scene.h>

#include "many_lights_scene.h"

namespace tessera::bench {

inline Scene oneLightField() {
  Scene s = fieldScene();
  addFieldLights(s, 1);
  return s;
}

inline Scene wallScene() {
  Scene s;
  s.materials.push_back(phongMaterial(Vec3(0.6f, 0.5f, 0.4f), Vec3(0.3f), 32.0f, Vec3(0.2f)));
  Mesh m;
  m.positions = {{-20, -12, -4}, {20, -12, -4}, {20, 12, -4}, {-20, 12, -4}};
  m.normals.assign(4, Vec3(0, 0, 1));
  m.indices = {0, 1, 2, 0, 2, 3};
  s.meshes.push_back(m);
  s.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  Camera c;
  c.yfov = 1.0471975512f;  // 60 degrees: the quad spans 2.3 x 1.7 times the view
  c.znear = 0.1f;
  c.camera_to_world = Mat4(1.0f);
  s.camera = c;
  Light l;
  l.type = LightType::Point;
  l.position = Vec3(0.5f, 0.3f, -1.0f);
  l.diffuse = l.specular = Vec3(1.0f);
  l.attenuation = Vec3(1.0f, 0.05f, 0.01f);
  s.lights.push_back(l);
  s.ambient = Vec3(0.03f);
  return s;
}

}  // namespace tessera::bench
