// Rendering a frame: the whole pipeline, stage by stage.
//
//   vertex stage    gbuffer/frame_geometry   instances to world and clip space
//   (Gouraud)       lighting/gouraud         the sum at each vertex
//   G-buffer pass   gbuffer/gbuffer_pass     clip, set up, bin; per tile raster + resolve
//   lighting pass   lighting/lighting_pass   the sum at each pixel (Phong, toon)
//   post passes     lighting/flat_pass, lighting/toon_outline
//
// One raster pass serves every shading variant asked for. All parallel work
// runs in one oneTBB task arena sized by RenderSettings::threads.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/frame_camera.h"
#include "core/image.h"
#include "core/progress.h"
#include "core/scene.h"
#include "gbuffer/gbuffer.h"
#include "lighting/cull.h"
#include "lighting/lighting_pass.h"
#include "lighting/shading_settings.h"

namespace tessera {

struct RenderSettings {
  std::optional<int> width, height;  // see resolveImageSize (core/frame_camera.h)
  int threads = 0;                   // 0: every core
  int tile_size = 64;                // raster tile side, 8..1024 pixels
  std::vector<ShadingVariant> variants{ShadingVariant::Phong};
  ShadingSettings shading;
  CullingMode culling = CullingMode::Tiles;  // per-tile light lists (lighting/cull.h)
  int lighting_tile = 16;                    // lighting tile side, 4..32 pixels
  bool light_count = false;  // fill Frame::light_count (lights evaluated per pixel)
  bool default_lights = true;  // SCENES.md's rig for a scene without lights and ambient
  // Bytes the frame may allocate (core/resource_budget.h); 0: half of memory.
  // render() refuses a larger frame with ErrorKind::Resource before allocating.
  uint64_t memory_budget = 0;
  // The default framing (SCENES.md) and its overrides. They apply when the
  // scene has no camera, or always with default_camera; otherwise they are
  // ignored with a warning.
  bool default_camera = false;       // frame the scene even when it has a camera
  std::optional<float> fov;          // yfov in radians, in (0, pi); the distance follows it
  std::optional<Vec3> look_from;     // eye (default: the framing's)
  std::optional<Vec3> look_at;       // target (default: the bounding box's centre)
  Progress* progress = nullptr;  // optional
};

struct RenderStats {
  int width = 0, height = 0, threads = 0, tile_size = 0;
  uint64_t triangles_in = 0, triangles_drawn = 0, triangles_invalid = 0;
  uint64_t triangles_culled = 0, triangles_degenerate = 0, triangles_outside = 0;
  uint64_t triangles_clipped = 0;
  size_t lights = 0;
  double vertex_ms = 0, bin_ms = 0, raster_ms = 0;
  double gbuffer_ms = 0, lighting_ms = 0, post_ms = 0;
  double culling_ms = 0;  // tile bounds + light lists, part of lighting_ms
  uint64_t light_pixel_evaluations = 0;
  double lights_per_pixel = 0;  // average over covered pixels
  std::string kernel;           // the lighting kernel's instruction set
};

struct VariantImage {
  ShadingVariant variant;
  RgbaImage image;  // linear RGB; A = 1 where geometry covers the pixel
};

struct Frame {
  FrameCamera camera;
  GBuffer gbuffer;
  std::vector<VariantImage> images;  // in the order of RenderSettings::variants
  Plane<float> light_count;  // when RenderSettings::light_count: lights evaluated per pixel
  RenderStats stats;
  std::vector<std::string> warnings;

  const RgbaImage* image(ShadingVariant v) const;
};

// Checks a scene built in code (or loaded) for broken references before
// anything is allocated: ErrorKind::Scene naming the element.
Status validateScene(const Scene& scene);

Expected<Frame> render(const Scene& scene, const RenderSettings& settings);

}  // namespace tessera
