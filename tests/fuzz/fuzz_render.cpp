// libFuzzer: a small random scene built in code -- triangles, instances,
// materials, lights, camera and settings, degenerate values included (zero
// and huge coordinates, NaN and Inf, singular matrices, znear = zfar, cones
// past 90 degrees) -- rendered at up to 48x48. render() must return a Frame
// or an Error, never crash, read out of bounds or overflow.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <tessera/renderer.h>

namespace {

using namespace tessera;

float pickFloat(FuzzedDataProvider& in) {
  static const float kSpecial[] = {0.0f,
                                   -0.0f,
                                   1.0f,
                                   -1.0f,
                                   0.5f,
                                   1e-30f,
                                   -1e-30f,
                                   1e30f,
                                   -1e30f,
                                   std::numeric_limits<float>::max(),
                                   -std::numeric_limits<float>::max(),
                                   std::numeric_limits<float>::denorm_min(),
                                   std::numeric_limits<float>::infinity(),
                                   -std::numeric_limits<float>::infinity(),
                                   std::numeric_limits<float>::quiet_NaN(),
                                   16384.0f,
                                   65536.0f};
  if (in.ConsumeIntegralInRange<int>(0, 7) == 0) return in.PickValueInArray(kSpecial);
  return in.ConsumeFloatingPointInRange<float>(-4.0f, 4.0f);
}

Vec3 pickVec3(FuzzedDataProvider& in) {
  const float x = pickFloat(in), y = pickFloat(in), z = pickFloat(in);
  return Vec3(x, y, z);
}

Mat4 pickMatrix(FuzzedDataProvider& in) {
  Mat4 m(1.0f);
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: break;  // identity
    case 1: m[3] = Vec4(pickVec3(in), 1.0f); break;
    case 2:  // scaled, possibly to zero or negative
      m[0][0] = pickFloat(in);
      m[1][1] = pickFloat(in);
      m[2][2] = pickFloat(in);
      m[3] = Vec4(pickVec3(in), 1.0f);
      break;
    default:
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = pickFloat(in);
  }
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  Scene scene;

  const int materials = in.ConsumeIntegralInRange<int>(1, 3);
  for (int i = 0; i < materials; ++i) {
    Material m = phongMaterial(pickVec3(in), pickVec3(in), pickFloat(in), pickVec3(in),
                               pickVec3(in));
    m.double_sided = in.ConsumeBool();
    scene.materials.push_back(m);
  }
  const int meshes = in.ConsumeIntegralInRange<int>(0, 3);
  for (int i = 0; i < meshes; ++i) {
    Mesh mesh;
    const int vertices = in.ConsumeIntegralInRange<int>(1, 24);
    for (int v = 0; v < vertices; ++v) {
      mesh.positions.push_back(pickVec3(in));
      mesh.normals.push_back(pickVec3(in));
    }
    const int triangles = in.ConsumeIntegralInRange<int>(0, 24);
    for (int t = 0; t < 3 * triangles; ++t)
      mesh.indices.push_back(in.ConsumeIntegralInRange<uint32_t>(0, uint32_t(vertices - 1)));
    mesh.material = in.ConsumeIntegralInRange<uint32_t>(0, uint32_t(materials - 1));
    scene.meshes.push_back(std::move(mesh));
  }
  if (meshes > 0) {
    const int instances = in.ConsumeIntegralInRange<int>(0, 4);
    for (int i = 0; i < instances; ++i)
      scene.instances.push_back(
          {in.ConsumeIntegralInRange<uint32_t>(0, uint32_t(meshes - 1)), pickMatrix(in)});
  }
  const int lights = in.ConsumeIntegralInRange<int>(0, 4);
  for (int i = 0; i < lights; ++i) {
    Light l;
    l.type = in.PickValueInArray({LightType::Point, LightType::Spot, LightType::Distant});
    l.ambient = pickVec3(in);
    l.diffuse = pickVec3(in);
    l.specular = pickVec3(in);
    l.position = pickVec3(in);
    l.direction = pickVec3(in);
    if (in.ConsumeBool()) l.attenuation = pickVec3(in);
    if (in.ConsumeBool()) l.range = pickFloat(in);
    l.inner_cone = pickFloat(in);
    l.outer_cone = pickFloat(in);
    l.spot_exponent = pickFloat(in);
    scene.lights.push_back(l);
  }
  if (in.ConsumeBool()) scene.ambient = pickVec3(in);
  if (in.ConsumeBool()) {
    Camera c;
    c.projection = in.ConsumeBool() ? ProjectionType::Perspective : ProjectionType::Orthographic;
    c.yfov = pickFloat(in);
    if (in.ConsumeBool()) c.aspect_ratio = pickFloat(in);
    c.xmag = pickFloat(in);
    c.ymag = pickFloat(in);
    c.znear = pickFloat(in);
    c.zfar = in.ConsumeBool() ? pickFloat(in) : kInfinity;
    c.camera_to_world = pickMatrix(in);
    scene.camera = c;
  }

  RenderSettings s;
  s.width = in.ConsumeIntegralInRange<int>(1, 48);
  s.height = in.ConsumeIntegralInRange<int>(1, 48);
  s.threads = in.ConsumeIntegralInRange<int>(1, 2);
  s.tile_size = in.PickValueInArray({8, 16, 24, 64});
  s.variants.clear();
  for (ShadingVariant v : {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Flat,
                           ShadingVariant::Toon})
    if (in.ConsumeBool()) s.variants.push_back(v);
  if (s.variants.empty()) s.variants.push_back(ShadingVariant::Phong);
  s.shading.specular = in.ConsumeBool() ? SpecularModel::Phong : SpecularModel::BlinnPhong;
  s.shading.ambient = in.ConsumeBool() ? AmbientMode::Seed : AmbientMode::OpenGL;
  s.shading.toon.bands = in.ConsumeIntegralInRange<int>(1, 8);
  s.shading.toon.outline_width = in.ConsumeIntegralInRange<int>(0, 3);
  s.default_lights = in.ConsumeBool();

  Expected<Frame> frame = render(scene, s);
  (void)frame;
  return 0;
}
