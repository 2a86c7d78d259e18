#include "core/render.h"

#include <chrono>
#include <string>
#include <thread>

#include <tbb/task_arena.h>

#include "core/resource_budget.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/flat_pass.h"
#include "lighting/gouraud.h"
#include "lighting/light_terms.h"
#include "lighting/lighting_pass.h"
#include "lighting/toon_outline.h"

namespace tessera {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool contains(const std::vector<ShadingVariant>& vs, ShadingVariant v) {
  for (ShadingVariant x : vs) {
    if (x == v) return true;
  }
  return false;
}

Error sceneError(const std::string& what) {
  return makeError(ErrorKind::Scene, "scene: " + what);
}

Status validateSettings(const RenderSettings& s) {
  if (s.threads < 0 || s.threads > 1024)
    return makeError(ErrorKind::Usage, "threads must be between 0 and 1024, got " +
                                           std::to_string(s.threads));
  if (s.tile_size < 8 || s.tile_size > 1024)
    return makeError(ErrorKind::Usage, "tile size must be between 8 and 1024, got " +
                                           std::to_string(s.tile_size));
  if (s.variants.empty()) return makeError(ErrorKind::Usage, "no shading variant requested");
  if (!(s.shading.blinn_scale > 0.0f) || !std::isfinite(s.shading.blinn_scale))
    return makeError(ErrorKind::Usage, "blinn scale must be a positive number");
  if (s.shading.toon.bands < 1 || s.shading.toon.bands > 256)
    return makeError(ErrorKind::Usage, "toon bands must be between 1 and 256");
  if (s.shading.toon.outline_width < 0 || s.shading.toon.outline_width > 64)
    return makeError(ErrorKind::Usage, "outline width must be between 0 and 64");
  if (s.lighting_tile < 4 || s.lighting_tile > 32)
    return makeError(ErrorKind::Usage, "lighting tile size must be between 4 and 32, got " +
                                           std::to_string(s.lighting_tile));
  return {};
}

// SCENES.md: a scene with no lights and no ambient gets a scene ambient of
// 0.1 and a distant light from over the viewer's shoulder.
void addDefaultLights(std::vector<Light>& lights, Vec3& ambient, const FrameCamera& camera) {
  ambient = Vec3(0.1f);
  Light l;
  l.name = "default";
  l.type = LightType::Distant;
  l.ambient = Vec3(0.0f);
  l.diffuse = l.specular = Vec3(1.0f);
  l.direction = glm::normalize(camera.forward - 0.5f * camera.up + 0.25f * camera.right);
  lights.push_back(l);
}

// SCENES.md's framing with RenderSettings' overrides: yfov (the distance
// keeps the bounding sphere in view), eye and target; the clip planes follow
// the eye's distance to the centre as the framing's do.
Camera framedCamera(const Bounds& bounds, const RenderSettings& s) {
  Camera c = defaultCamera(bounds);
  if (!s.fov && !s.look_from && !s.look_at) return c;
  Vec3 centre(0.0f);
  float r = 1.0f;
  if (!bounds.empty()) {
    centre = 0.5f * (bounds.lo + bounds.hi);
    r = std::max(0.5f * glm::length(bounds.hi - bounds.lo), 1e-6f);
  }
  if (s.fov) c.yfov = *s.fov;
  const Vec3 target = s.look_at.value_or(centre);
  const Vec3 eye = s.look_from.value_or(target + Vec3(0.0f, 0.0f, r / std::sin(0.5f * c.yfov)));
  Vec3 forward = target - eye;
  if (!(glm::length(forward) > 0.0f)) forward = Vec3(0.0f, 0.0f, -1.0f);
  forward = glm::normalize(forward);
  // World +Y is up unless the view is along it.
  const Vec3 up_hint = std::fabs(forward.y) > 0.999f ? Vec3(0.0f, 0.0f, -1.0f) : Vec3(0, 1, 0);
  const Vec3 right = glm::normalize(glm::cross(forward, up_hint));
  const Vec3 up = glm::cross(right, forward);
  c.camera_to_world = Mat4(Vec4(right, 0.0f), Vec4(up, 0.0f), Vec4(-forward, 0.0f), Vec4(eye, 1.0f));
  const float dist = glm::length(centre - eye);
  c.znear = std::max((dist - r) / 2.0f, std::max(dist, r) * 1e-4f);
  c.zfar = 1.5f * (dist + r);
  return c;
}

}  // namespace

const RgbaImage* Frame::image(ShadingVariant v) const {
  for (const VariantImage& vi : images) {
    if (vi.variant == v) return &vi.image;
  }
  return nullptr;
}

Status validateScene(const Scene& scene) {
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    const std::string where = "meshes[" + std::to_string(m) + "]";
    if (mesh.normals.size() != mesh.positions.size())
      return sceneError(where + " has " + std::to_string(mesh.normals.size()) + " normals for " +
                        std::to_string(mesh.positions.size()) + " positions");
    if (mesh.indices.size() % 3 != 0)
      return sceneError(where + " index count is not a multiple of 3");
    if (mesh.material >= scene.materials.size())
      return sceneError(where + " material " + std::to_string(mesh.material) + " out of range");
    for (uint32_t i : mesh.indices) {
      if (i >= mesh.positions.size())
        return sceneError(where + " index " + std::to_string(i) + " past the vertex count " +
                          std::to_string(mesh.positions.size()));
    }
  }
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    if (scene.instances[i].mesh >= scene.meshes.size())
      return sceneError("instances[" + std::to_string(i) + "] mesh out of range");
  }
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const std::string where = "lights[" + std::to_string(i) + "]";
    if (!isFinite(l.ambient) || !isFinite(l.diffuse) || !isFinite(l.specular) ||
        !isFinite(l.position) || !isFinite(l.direction) || !isFinite(l.attenuation))
      return sceneError(where + " has a non-finite value");
    if (!(l.range > 0.0f)) return sceneError(where + " range must be positive");
    if (l.attenuation.x < 0 || l.attenuation.y < 0 || l.attenuation.z < 0 ||
        l.attenuation == Vec3(0.0f))
      return sceneError(where + " attenuation must be non-negative and not all zero");
  }
  if (!isFinite(scene.ambient)) return sceneError("ambient is not finite");
  return {};
}

Expected<Frame> render(const Scene& scene, const RenderSettings& settings) {
  if (Status s = validateSettings(settings); !s) return s.error();
  if (Status s = validateScene(scene); !s) return s.error();
  if (Status s = checkFrameBudget(scene, settings, settings.memory_budget, "scene"); !s)
    return s.error();

  Frame frame;
  Camera camera;
  if (scene.camera && !settings.default_camera) {
    camera = *scene.camera;
    if (settings.fov || settings.look_from || settings.look_at)
      frame.warnings.push_back(
          "the field of view and look-from/look-at apply to the default camera; the scene's "
          "camera is used (choose the default camera to frame the scene)");
  } else {
    if (settings.fov && !(*settings.fov > 0.0f && *settings.fov < kPi))
      return makeError(ErrorKind::Usage, "field of view must be between 0 and 180 degrees");
    camera = framedCamera(sceneBounds(scene), settings);
  }
  Expected<ImageSize> size = resolveImageSize(settings.width, settings.height, &camera);
  if (!size) return size.error();
  frame.camera = makeFrameCamera(camera, size->width, size->height);

  std::vector<Light> lights = scene.lights;
  Vec3 ambient = scene.ambient;
  if (lights.empty() && ambient == Vec3(0.0f)) {
    if (settings.default_lights) {
      addDefaultLights(lights, ambient, frame.camera);
      frame.warnings.push_back("scene has no lights: using the default light rig");
    } else {
      frame.warnings.push_back("scene has no lights and default lights are off");
    }
  }
  if (scene.instances.empty()) frame.warnings.push_back("scene has no meshes");
  const LightSet light_set = prepareLights(lights, ambient, settings.shading.ambient);

  const int threads = settings.threads > 0
                          ? settings.threads
                          : int(std::max(1u, std::thread::hardware_concurrency()));
  RenderStats& st = frame.stats;
  st.width = size->width;
  st.height = size->height;
  st.threads = threads;
  st.tile_size = settings.tile_size;
  st.lights = lights.size();

  Progress* progress = settings.progress;
  Status failure;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    auto t0 = Clock::now();
    if (progress) progress->begin("geometry", 1);
    Expected<FrameGeometry> geometry = buildFrameGeometry(scene, frame.camera);
    if (!geometry) {
      failure = geometry.error();
      return;
    }
    const bool gouraud = contains(settings.variants, ShadingVariant::Gouraud);
    if (gouraud) shadeVertices(*geometry, frame.camera, light_set, settings.shading);
    st.vertex_ms = msSince(t0);
    if (progress) progress->end();

    if (progress) progress->begin("gbuffer", 1);
    t0 = Clock::now();
    const GBufferPassStats gs =
        renderGBuffer(*geometry, frame.camera, RasterSettings{settings.tile_size, gouraud},
                      frame.gbuffer);
    st.gbuffer_ms = st.vertex_ms + msSince(t0);
    st.bin_ms = gs.bin_ms;
    st.raster_ms = gs.raster_ms;
    st.triangles_in = gs.bins.triangles_in;
    st.triangles_drawn = gs.bins.triangles_drawn;
    st.triangles_invalid = gs.bins.triangles_invalid;
    st.triangles_culled = gs.bins.triangles_culled;
    st.triangles_degenerate = gs.bins.triangles_degenerate;
    st.triangles_outside = gs.bins.triangles_outside;
    st.triangles_clipped = gs.bins.triangles_clipped;
    if (progress) progress->end();

    LightingOptions lighting;
    lighting.culling = settings.culling;
    lighting.tile_size = settings.lighting_tile;
    st.kernel = std::string(isaName(lighting.isa));
    bool counted = false;  // the light-count plane is filled by the first lit variant
    auto light = [&](bool toon, RgbaImage& image) {
      lighting.toon = toon;
      Plane<float>* count = settings.light_count && !counted ? &frame.light_count : nullptr;
      const LightingStats ls = shadeGBuffer(frame.gbuffer, frame.camera, light_set,
                                            settings.shading, lighting, image, count);
      if (!counted) {
        st.culling_ms = ls.bounds_ms + ls.cull_ms;
        st.light_pixel_evaluations = ls.light_pixel_evaluations;
        st.lights_per_pixel = ls.averageLightsPerPixel();
      }
      counted = true;
    };
    for (ShadingVariant v : settings.variants) {
      if (progress) progress->begin(std::string(variantName(v)), 1);
      t0 = Clock::now();
      VariantImage vi{v, {}};
      switch (v) {
        case ShadingVariant::Phong:
          light(false, vi.image);
          st.lighting_ms += msSince(t0);
          break;
        case ShadingVariant::Gouraud:
          copyGouraud(frame.gbuffer, vi.image);
          st.post_ms += msSince(t0);
          break;
        case ShadingVariant::Flat:
          shadeFlat(frame.gbuffer, *geometry, frame.camera, light_set, settings.shading,
                    vi.image);
          st.post_ms += msSince(t0);
          break;
        case ShadingVariant::Toon:
          light(true, vi.image);
          drawToonOutlines(frame.gbuffer, settings.shading.toon, vi.image);
          st.post_ms += msSince(t0);
          break;
      }
      frame.images.push_back(std::move(vi));
      if (progress) progress->end();
    }
    if (settings.light_count && !counted) {  // no lit variant: count with a Phong pass
      RgbaImage unused;
      light(false, unused);
    }
  });
  if (!failure) return failure.error();
  return frame;
}

}  // namespace tessera
