// Rendering frames: a Renderer owns everything a frame needs (its thread
// arena, the vertex stage's arrays, the triangle bins, the lighting tiles'
// bounds and light lists) and renders frame after frame into a caller-owned
// Frame, reusing every buffer when the size is unchanged.
//
//   tessera::Renderer renderer;                // or Renderer(2): two threads
//   tessera::Frame frame;                      // reused across frames
//   for (...) {
//     settings.width = 1920; settings.height = 1080;
//     if (tessera::Status s = renderer.render(scene, settings, frame); !s) ...
//     tessera::writeFrameExr(path, frame.images[0].image, frame.gbuffer, {});
//   }
//
// One frame runs, in order (the folders hold the stages):
//   vertex stage    gbuffer/   instances to world and clip space (Gouraud: lit per vertex)
//   G-buffer pass   gbuffer/   clip, set up, bin; per tile raster + resolve
//   lighting pass   lighting/  tile depth bounds and light lists once, then every lit variant
//   post passes     lighting/  flat shading, toon outlines
//
// One raster pass and one set of light lists serve every variant asked for.
// The image of a frame depends only on the scene and the settings: never on
// the thread count, and never on what the renderer drew before.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <tessera/error.h>
#include <tessera/frame_camera.h>
#include <tessera/gbuffer.h>
#include <tessera/image.h>
#include <tessera/progress.h>
#include <tessera/scene.h>
#include <tessera/shading.h>

namespace tessera {

// What to render: the per-frame request.
struct RenderSettings {
  // Image size in pixels; see resolveImageSize (<tessera/frame_camera.h>) for
  // what a missing one becomes.
  std::optional<int> width, height;
  // Render only this part of the frame (full-frame pixel coordinates): its
  // pixels equal a full render's bit for bit, in every plane and image.
  // Outside it, each raster tile (tile_size) is either rendered as the full
  // frame is, where it meets the region or the few pixels around it that the
  // toon outlines read, or left empty: the G-buffer's empty values and
  // transparent black. Buffers stay full-frame size. Must lie inside the image.
  std::optional<PixelRect> region;
  // Worker threads; 0: the Renderer's own count (every core by default).
  int threads = 0;
  int tile_size = 64;  // raster tile side, 8..1024 pixels
  std::vector<ShadingVariant> variants{ShadingVariant::Phong};
  ShadingSettings shading;
  CullingMode culling = CullingMode::Tiles;
  int lighting_tile = 16;      // lighting tile side, 4..32 pixels
  bool light_count = false;    // fill Frame::light_count (lights evaluated per pixel)
  // Fill the G-buffer's per-pixel ka, kd, ks, ke and shininess planes even
  // where every pixel of a material has its coefficients (no textures, no
  // vertex colours) and the material table would do (<tessera/gbuffer.h>):
  // for code that reads the planes directly. 52 bytes a pixel more.
  bool per_pixel_coefficients = false;
  // The beauty image is written over the G-buffer's own memory instead of
  // fresh planes: its R and G take the depth and view_depth planes once the
  // lighting's tile bounds have read them, its B and A the position.x and .y
  // planes, which the shading reads at each pixel before it writes that
  // pixel. A frame whose only variant is Phong then touches no fresh memory
  // for its image (33 MB at 1080p), which a one-frame process pays for in
  // page faults (the CLI sets it when it writes nothing from the G-buffer).
  // The frame's gbuffer.depth, view_depth, position.x and position.y are
  // left empty (unless the render fails or is cancelled first); the next
  // such frame takes them back from the image, so a steady frame still
  // allocates nothing. Ignored with any other variant.
  bool image_takes_gbuffer_planes = false;
  bool default_lights = true;  // the default rig for a scene without lights and ambient
  // Bytes the frame may allocate (the G-buffer, the images, the vertex
  // stage, the bins, the lights); 0: half of this process's memory. A larger
  // frame is refused with ErrorKind::Resource before anything is allocated.
  uint64_t memory_budget = 0;
  // This frame's camera instead of the scene's (the scene is not changed, so
  // several renderers may draw one scene from different cameras at once).
  std::optional<Camera> camera;
  // The default framing (docs/scene-conventions.md) and its overrides. They
  // apply when neither the settings nor the scene have a camera, or always
  // with default_camera; otherwise they are ignored with a warning.
  bool default_camera = false;    // frame the scene even when it has a camera
  std::optional<float> fov;       // yfov in radians, in (0, pi); the distance follows it
  std::optional<Vec3> look_from;  // eye (default: the framing's)
  std::optional<Vec3> look_at;    // target (default: the bounding box's centre)
  // Animation (<tessera/animation.h>): a scene with animations is drawn posed
  // (poseScene) at `time` seconds with the animations `animation` selects;
  // the pose depends only on the time, never on the frames drawn before.
  double time = 0.0;
  AnimationSelection animation;
};

// Progress and cancellation for one render; both optional, both outlive it.
struct RenderControl {
  ProgressListener* progress = nullptr;
  const CancelFlag* cancel = nullptr;
};

struct RenderStats {
  int width = 0, height = 0, threads = 0, tile_size = 0;
  uint64_t triangles_in = 0, triangles_drawn = 0, triangles_invalid = 0;
  uint64_t triangles_culled = 0, triangles_degenerate = 0, triangles_outside = 0;
  uint64_t triangles_clipped = 0;
  size_t lights = 0;
  // Milliseconds, wall time. gbuffer_ms includes vertex_ms, bin_ms and raster_ms.
  double vertex_ms = 0, bin_ms = 0, raster_ms = 0;
  double gbuffer_ms = 0, lighting_ms = 0, post_ms = 0;
  double culling_ms = 0;  // tile bounds + light lists, part of lighting_ms
  // Allocating this frame's large buffers and the first touches made ahead
  // of the passes (the vertex arrays, the bins' offsets and entries, light
  // lists, image planes); 0 when all were reused. Part of the stage times
  // above (each stage allocates what it fills); first touches inside
  // parallel tasks add up over the threads. Not in it: the memory a pass
  // faults in as it first writes it (the G-buffer planes, the binned
  // setups), whose faults are in that stage's time alone.
  double alloc_ms = 0;
  // Bytes of large buffers (4 KiB and up, core/huge_pages.h) allocated
  // during the frame: 0 on a frame that reused everything. Counted for the
  // whole process, so a render on another Renderer at the same time adds its own.
  uint64_t alloc_bytes = 0;
  int light_list_builds = 0;  // times the light lists were built (once per frame at most)
  uint64_t light_pixel_evaluations = 0;
  double lights_per_pixel = 0;  // average over covered pixels
  std::string kernel;           // the lighting kernel's instruction set
};

struct VariantImage {
  ShadingVariant variant;
  RgbaImage image;  // linear RGB; A = 1 where geometry covers the pixel
};

// One rendered frame. Owned by the caller; a Renderer reuses its buffers when
// it renders into it again at the same size. Not thread-safe: one render at a
// time, and no reading while it is being rendered into.
struct Frame {
  FrameCamera camera;
  PixelRect region;  // the part rendered: RenderSettings::region, or the whole frame
  GBuffer gbuffer;
  std::vector<VariantImage> images;  // in the order of RenderSettings::variants
  Plane<float> light_count;  // when RenderSettings::light_count: lights evaluated per pixel
  RenderStats stats;
  std::vector<std::string> warnings;  // this frame's, one line each

  const RgbaImage* image(ShadingVariant v) const;
};

// Renders frames, one at a time, reusing its buffers from frame to frame:
// after the first frame of a size, a frame allocates nothing but what grows
// (more triangles, more lights). Scene, camera, size and settings may all
// change between frames. Not thread-safe: one render() at a time per
// Renderer (use one Renderer per thread that renders).
class Renderer {
 public:
  // threads: worker threads, 0 for every core.
  explicit Renderer(int threads = 0);
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders `scene` into `frame`. On error (ErrorKind::Usage, Scene,
  // Resource or Cancelled) the frame's contents are unspecified.
  Status render(const Scene& scene, const RenderSettings& settings, Frame& frame,
                const RenderControl& control = {});

  int threads() const;  // the default thread count (RenderSettings::threads = 0)

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// One frame with a fresh Renderer: allocates everything, for a single image.
Expected<Frame> render(const Scene& scene, const RenderSettings& settings,
                       const RenderControl& control = {});

// Checks a scene built in code (or loaded) for broken references before
// anything is allocated: ErrorKind::Scene naming the element.
Status validateScene(const Scene& scene);

}  // namespace tessera
