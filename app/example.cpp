// A scene built in code, rendered in a frame loop and written: the library
// in about a hundred lines, through the public headers only.
// Run: build/app/tessera_example out/example.exr
#include <cstdio>

#include <tessera/output.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>

using namespace tessera;

// A unit quad in the XZ plane, facing +Y.
Mesh floorQuad(uint32_t material) {
  Mesh m;
  m.positions = {{-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}};
  m.normals.assign(4, Vec3(0, 1, 0));
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

int main(int argc, char** argv) {
  const char* out = argc > 1 ? argv[1] : "example.exr";

  // 1. The scene: a mesh, a material, an instance, lights and a camera.
  Scene scene;
  scene.materials.push_back(phongMaterial(/*diffuse=*/{0.8f, 0.5f, 0.3f},
                                          /*specular=*/{0.5f, 0.5f, 0.5f},
                                          /*shininess=*/32.0f, /*ambient=*/{0.8f, 0.5f, 0.3f}));
  scene.meshes.push_back(floorQuad(0));
  Mat4 place(4.0f);  // scale the quad to 8 x 8 units
  place[3] = Vec4(0, 0, 0, 1);
  scene.instances.push_back({0, place});
  scene.ambient = Vec3(0.05f);

  Light lamp;
  lamp.type = LightType::Point;
  lamp.position = {0.0f, 1.5f, 0.0f};
  lamp.attenuation = {1.0f, 0.09f, 0.032f};
  scene.lights.push_back(lamp);

  Light spot;
  spot.type = LightType::Spot;
  spot.position = {2.0f, 3.0f, 2.0f};
  spot.direction = glm::normalize(Vec3(-1.0f, -1.5f, -1.0f));
  spot.diffuse = spot.specular = {0.4f, 0.6f, 1.0f};
  spot.inner_cone = 0.2f;
  spot.outer_cone = 0.4f;
  scene.lights.push_back(spot);

  Camera camera;
  camera.yfov = 0.8f;
  camera.znear = 0.1f;
  camera.camera_to_world = Mat4(1.0f);
  camera.camera_to_world[1] = Vec4(0, 0.8f, -0.6f, 0);  // tilted down 37 degrees
  camera.camera_to_world[2] = Vec4(0, 0.6f, 0.8f, 0);
  camera.camera_to_world[3] = Vec4(0, 4.0f, 5.0f, 1);
  scene.camera = camera;

  // 2. The settings: size, the variants to shade from one raster pass.
  RenderSettings settings;
  settings.width = 640;
  settings.height = 360;
  settings.variants = {ShadingVariant::Phong, ShadingVariant::Toon};
  settings.shading.specular = SpecularModel::BlinnPhong;

  // 3. A frame loop: one Renderer and one Frame, reused. The first frame
  //    allocates; the others reuse every buffer. The lamp moves each frame.
  Renderer renderer;  // every core; Renderer(2) for two threads
  Frame frame;
  for (int f = 0; f < 3; ++f) {
    scene.lights[0].position.x = -1.0f + float(f);
    if (Status s = renderer.render(scene, settings, frame); !s) {
      std::fprintf(stderr, "render failed: %s\n", s.error().message.c_str());
      return 1;
    }
    std::printf("frame %d: %.1f ms G-buffer, %.1f ms lighting\n", f, frame.stats.gbuffer_ms,
                frame.stats.lighting_ms);
  }

  // 4. Read the results: the G-buffer planes and each variant's image.
  const GBuffer& gb = frame.gbuffer;
  const size_t centre = gb.index(gb.width / 2, gb.height / 2);
  std::printf("centre pixel: depth %.3f, normal (%.2f, %.2f, %.2f)\n", gb.view_depth[centre],
              gb.normal.x[centre], gb.normal.y[centre], gb.normal.z[centre]);

  // 5. Write the last frame's Phong image with depth and normal AOVs.
  const RgbaImage& phong = *frame.image(ShadingVariant::Phong);
  if (Status s = writeFrameExr(out, phong, gb, {Aov::Depth, Aov::Normal}); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return 1;
  }
  std::printf("wrote %s (%dx%d)\n", out, gb.width, gb.height);
  return 0;
}
