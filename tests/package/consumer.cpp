// Renders a triangle through the installed headers and library.
#include <tessera/renderer.h>

int main() {
  tessera::Scene scene;
  scene.materials.push_back(tessera::phongMaterial({1, 1, 1}, {0, 0, 0}, 1.0f));
  tessera::Mesh tri;
  tri.positions = {{-1, -1, -3}, {1, -1, -3}, {0, 1, -3}};
  tri.normals.assign(3, {0, 0, 1});
  tri.indices = {0, 1, 2};
  scene.meshes.push_back(tri);
  scene.instances.push_back({0, tessera::Mat4(1.0f)});
  tessera::RenderSettings settings;
  settings.width = 32;
  settings.height = 32;
  auto frame = tessera::render(scene, settings);
  return frame && frame->gbuffer.visibility[16 * 32 + 16] != tessera::kNoPrimitive ? 0 : 1;
}
