#include <tessera/renderer.h>

#include <memory>
#include <string>
#include <thread>
#include <utility>

#include <tbb/task_arena.h>

#include "core/huge_pages.h"
#include "core/stopwatch.h"
#include "render/frame_budget.h"
#include "scene/pose.h"
#include "gbuffer/frame_geometry.h"
#include "gbuffer/gbuffer_pass.h"
#include "lighting/flat_pass.h"
#include "lighting/gouraud.h"
#include "lighting/light_terms.h"
#include "lighting/lighting_pass.h"
#include "lighting/toon_outline.h"

namespace tessera {
namespace {

bool contains(const std::vector<ShadingVariant>& vs, ShadingVariant v) {
  for (ShadingVariant x : vs) {
    if (x == v) return true;
  }
  return false;
}

Error sceneError(const std::string& what) {
  return makeError(ErrorKind::Scene, "scene: " + what);
}

int defaultThreads() { return int(std::max(1u, std::thread::hardware_concurrency())); }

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

// Stage boundaries for the progress listener; none when there is none.
class StageScope {
 public:
  StageScope(ProgressListener* progress, std::string_view stage) : progress_(progress) {
    if (progress_) progress_->begin(stage, 1);
  }
  ~StageScope() {
    if (progress_) progress_->end();
  }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;

 private:
  ProgressListener* progress_;
};

Error cancelledError() { return makeError(ErrorKind::Cancelled, "render cancelled"); }

// RenderSettings::image_takes_gbuffer_planes. After LightingPass::prepare:
// depth and view_depth have been read (by the tile bounds) and are not read
// again; position.x and .y are read by the shading at each pixel before it
// writes that pixel (LightingPass keeps their addresses from prepare()).
void lendPlanesToImage(GBuffer& gbuffer, RgbaImage& image) {
  image.r = std::exchange(gbuffer.depth, Plane<float>{});
  image.g = std::exchange(gbuffer.view_depth, Plane<float>{});
  image.b = std::exchange(gbuffer.position.x, Plane<float>{});
  image.a = std::exchange(gbuffer.position.y, Plane<float>{});
}
// Before the next such frame: the G-buffer takes them back (a frame whose
// image did not take them, or that failed before it did, still has them).
void returnImagePlanes(Frame& frame) {
  GBuffer& gb = frame.gbuffer;
  if (frame.images.empty() || !gb.depth.empty() || !gb.view_depth.empty() ||
      !gb.position.x.empty() || !gb.position.y.empty())
    return;
  RgbaImage& image = frame.images[0].image;
  const size_t n = gb.pixelCount();  // a caller may have changed the image since
  if (image.r.size() != n || image.g.size() != n || image.b.size() != n || image.a.size() != n)
    return;  // the G-buffer then makes new planes
  gb.depth = std::move(image.r);
  gb.view_depth = std::move(image.g);
  gb.position.x = std::move(image.b);
  gb.position.y = std::move(image.a);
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

// Everything a frame needs besides the Frame itself, kept from frame to
// frame: the arena, the vertex stage's arrays, the bins and the lighting
// pass's tiles. Each is reshaped, not reallocated, when the frame's sizes
// stay within what it already holds.
struct Renderer::State {
  int default_threads = 0;
  int arena_threads = 0;
  std::unique_ptr<tbb::task_arena> arena;
  FrameGeometry geometry;
  GBufferPass gbuffer_pass;
  LightingPass lighting_pass;
  std::vector<Light> rig;  // the default lights, for a scene without any
  Scene posed;  // animation (issue 14): the scene posed at RenderSettings::time, reused

  tbb::task_arena& arenaFor(int threads) {
    if (!arena || arena_threads != threads) {
      arena = std::make_unique<tbb::task_arena>(threads);
      arena_threads = threads;
    }
    return *arena;
  }
};

Renderer::Renderer(int threads) : state_(std::make_unique<State>()) {
  state_->default_threads = threads > 0 ? threads : defaultThreads();
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

int Renderer::threads() const { return state_->default_threads; }

Status Renderer::render(const Scene& unposed, const RenderSettings& settings, Frame& frame,
                        const RenderControl& control) {
  if (Status s = validateSettings(settings); !s) return s;
  // Animation (issue 14): an animated scene is drawn posed at settings.time;
  // everything below draws `scene`, the pose or the scene as given.
  const Scene* drawn = &unposed;
  if (sceneIsAnimated(unposed)) {
    if (Status s = poseScene(unposed, settings.time, settings.animation, state_->posed); !s)
      return s;
    drawn = &state_->posed;
  }
  const Scene& scene = *drawn;
  if (Status s = validateScene(scene); !s) return s;
  if (Status s = checkFrameBudget(scene, settings, ""); !s) return s;

  frame.warnings.clear();
  frame.stats = RenderStats{};
  Camera camera;
  // Animation (issue 14): a settings.camera that is one of the scene's follows its node.
  std::optional<Camera> posed_camera;
  if (settings.camera && drawn != &unposed)
    posed_camera = posedCamera(unposed, scene, *settings.camera);
  const std::optional<Camera>& chosen =
      posed_camera ? posed_camera : settings.camera ? settings.camera : scene.camera;
  if (chosen && !settings.default_camera) {
    camera = *chosen;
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
  const PixelRect whole{0, 0, size->width, size->height};
  if (settings.region) {
    const PixelRect& r = *settings.region;
    if (r.empty() || r.x0 < 0 || r.y0 < 0 || r.x1 > size->width || r.y1 > size->height)
      return makeError(ErrorKind::Usage,
                       "region " + std::to_string(r.x0) + "," + std::to_string(r.y0) + "," +
                           std::to_string(r.x1) + "," + std::to_string(r.y1) +
                           " is empty or not inside the " + std::to_string(size->width) + "x" +
                           std::to_string(size->height) + " image");
  }
  frame.region = settings.region.value_or(whole);
  frame.camera = makeFrameCamera(camera, size->width, size->height);

  State& state = *state_;
  // The scene's lights as they are (a million lights are 128 MB: not
  // copied per frame), or the default rig.
  const std::vector<Light>* lights = &scene.lights;
  Vec3 ambient = scene.ambient;
  if (scene.lights.empty() && ambient == Vec3(0.0f)) {
    if (settings.default_lights) {
      state.rig.clear();
      addDefaultLights(state.rig, ambient, frame.camera);
      lights = &state.rig;
      frame.warnings.push_back("scene has no lights: using the default light rig");
    } else {
      frame.warnings.push_back("scene has no lights and default lights are off");
    }
  }
  if (scene.instances.empty()) frame.warnings.push_back("scene has no meshes");
  const LightSet light_set = prepareLights(*lights, ambient, settings.shading.ambient);

  const int threads = settings.threads > 0 ? settings.threads : state.default_threads;
  RenderStats& st = frame.stats;
  st.width = size->width;
  st.height = size->height;
  st.threads = threads;
  st.tile_size = settings.tile_size;
  st.lights = lights->size();

  ProgressListener* const progress = control.progress;
  auto cancelled = [&] {
    return control.cancel && control.cancel->load(std::memory_order_relaxed);
  };
  // The images, one per variant in the order asked for; a reused frame keeps
  // the planes of the variant it had in the same place.
  frame.images.resize(settings.variants.size());
  for (size_t i = 0; i < settings.variants.size(); ++i)
    frame.images[i].variant = settings.variants[i];
  if (!settings.light_count) frame.light_count = Plane<float>{};

  // RenderSettings::image_takes_gbuffer_planes: the planes the last frame's
  // image took go back to the G-buffer, whatever this frame asks for.
  returnImagePlanes(frame);
  const bool image_takes_planes = settings.image_takes_gbuffer_planes &&
                                  settings.variants.size() == 1 &&
                                  settings.variants[0] == ShadingVariant::Phong;

  Status failure;
  // What this frame allocates (G-buffer, images, geometry, bins, lists): the
  // allocator's totals before and after.
  const large::Counters before = large::counters();
  state.arenaFor(threads).execute([&] {
    Stopwatch clock;
    const bool gouraud = contains(settings.variants, ShadingVariant::Gouraud);
    {
      StageScope stage(progress, "geometry");
      if (Status s = buildFrameGeometry(scene, frame.camera, state.geometry); !s) {
        failure = s;
        return;
      }
      if (gouraud) shadeVertices(state.geometry, frame.camera, light_set, settings.shading);
      st.vertex_ms = clock.ms();
    }
    if (cancelled()) {
      failure = cancelledError();
      return;
    }

    {
      StageScope stage(progress, "gbuffer");
      clock.restart();
      RasterSettings raster{settings.tile_size, PixelRect{}, control.cancel, gouraud};
      raster.per_pixel_coefficients = settings.per_pixel_coefficients;
      if (settings.region) {
        // Grown by the toon outlines' reach, so the pixels at the region's
        // edge see the same neighbours as in the full frame.
        const int m = settings.shading.toon.outline_width + 1;
        const PixelRect& r = *settings.region;
        raster.only = PixelRect{r.x0 - m, r.y0 - m, r.x1 + m, r.y1 + m};
      }
      const GBufferPassStats gs =
          state.gbuffer_pass.render(state.geometry, frame.camera, raster, frame.gbuffer);
      st.gbuffer_ms = st.vertex_ms + clock.ms();
      st.bin_ms = gs.bin_ms;
      st.raster_ms = gs.raster_ms;
      st.triangles_in = gs.bins.triangles_in;
      st.triangles_drawn = gs.bins.triangles_drawn;
      st.triangles_invalid = gs.bins.triangles_invalid;
      st.triangles_culled = gs.bins.triangles_culled;
      st.triangles_degenerate = gs.bins.triangles_degenerate;
      st.triangles_outside = gs.bins.triangles_outside;
      st.triangles_clipped = gs.bins.triangles_clipped;
    }
    if (cancelled()) {
      failure = cancelledError();
      return;
    }

    LightingOptions lighting;
    lighting.culling = settings.culling;
    lighting.tile_size = settings.lighting_tile;
    st.kernel = std::string(isaName(lighting.isa));
    // Tile bounds and light lists once, for every lit variant (and the
    // light-count plane): built on first use.
    bool prepared = false, counted = false;
    auto light = [&](bool toon, RgbaImage& image) {
      if (!prepared) {
        Stopwatch cull_clock;
        const LightingStats ps =
            state.lighting_pass.prepare(frame.gbuffer, frame.camera, light_set, lighting);
        st.culling_ms = ps.bounds_ms + ps.cull_ms;
        st.light_list_builds = 1;
        st.lighting_ms += cull_clock.ms();
        prepared = true;
        if (image_takes_planes) lendPlanesToImage(frame.gbuffer, image);
      }
      Plane<float>* count = settings.light_count && !counted ? &frame.light_count : nullptr;
      const LightingStats ls =
          state.lighting_pass.shade(settings.shading, toon, image, count, control.cancel);
      if (!counted) {
        st.light_pixel_evaluations = ls.light_pixel_evaluations;
        st.lights_per_pixel = ls.averageLightsPerPixel();
      }
      counted = true;
    };
    for (VariantImage& vi : frame.images) {
      if (cancelled()) {
        failure = cancelledError();
        return;
      }
      StageScope stage(progress, variantName(vi.variant));
      clock.restart();
      switch (vi.variant) {
        case ShadingVariant::Phong:
          light(false, vi.image);
          st.lighting_ms += clock.ms();
          break;
        case ShadingVariant::Gouraud:
          copyGouraud(frame.gbuffer, vi.image);
          st.post_ms += clock.ms();
          break;
        case ShadingVariant::Flat:
          shadeFlat(frame.gbuffer, state.geometry, frame.camera, light_set, settings.shading,
                    vi.image);
          st.post_ms += clock.ms();
          break;
        case ShadingVariant::Toon:
          light(true, vi.image);
          drawToonOutlines(frame.gbuffer, settings.shading.toon, vi.image);
          st.post_ms += clock.ms();
          break;
      }
    }
    if (settings.light_count && !counted) {  // no lit variant: count with a Phong pass
      RgbaImage unused;
      light(false, unused);
    }
    // A cancellation during the last pass left tiles unshaded.
    if (cancelled()) failure = cancelledError();
  });
  const large::Counters after = large::counters();
  st.alloc_bytes = after.bytes - before.bytes;
  st.alloc_ms =
      double((after.alloc_ns - before.alloc_ns) + (after.touch_ns - before.touch_ns)) * 1e-6;
  return failure;
}

Expected<Frame> render(const Scene& scene, const RenderSettings& settings,
                       const RenderControl& control) {
  Renderer renderer(settings.threads);
  Frame frame;
  if (Status s = renderer.render(scene, settings, frame, control); !s) return s.error();
  return frame;
}

}  // namespace tessera
