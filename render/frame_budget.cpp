#include "render/frame_budget.h"

#include <algorithm>
#include <limits>

#include <tessera/frame_camera.h>
#include <tessera/renderer.h>
#include <tessera/gbuffer.h>

#include "core/memory_budget.h"

namespace tessera {
namespace {

// Bytes per unit, each rounded up from what the stages store:
// an RGBA float image per shading variant (4 x float);
constexpr uint64_t kImageBytesPerPixel = 16;
// the Gouraud colour plane (3 x float);
constexpr uint64_t kGouraudBytesPerPixel = 12;
// an instanced vertex: clip (16) + world position (12) + normal (12) + material
// (4) = 44, plus front and back colours (24) for Gouraud, rounded up;
constexpr uint64_t kBytesPerVertex = 72;
// a triangle: 3 indices + material (16), set-up edge functions and depth plane
// in fixed point (~100), bin entries of a triangle over a few tiles, clipped
// pieces; rounded up generously;
constexpr uint64_t kBytesPerTriangle = 192;
// a light, prepared (SoA terms) plus per-tile culling lists.
constexpr uint64_t kBytesPerLight = 256;

constexpr uint64_t kMiB = uint64_t{1} << 20;

std::string mib(uint64_t bytes) { return std::to_string((bytes + kMiB - 1) / kMiB) + " MiB"; }

}  // namespace

FrameFootprint estimateFrame(const FrameSize& size) {
  FrameFootprint f;
  const uint64_t pixels =
      saturatingMul(static_cast<uint64_t>(std::max(0, size.width)),
                    static_cast<uint64_t>(std::max(0, size.height)));
  uint64_t per_pixel = static_cast<uint64_t>(GBuffer::kBytesPerPixel) +
                       kImageBytesPerPixel * std::max<size_t>(1, size.variants);
  if (size.gouraud) per_pixel += kGouraudBytesPerPixel;
  if (size.per_pixel_coefficients) per_pixel += GBuffer::kCoefficientBytesPerPixel;
  f.pixels = saturatingMul(pixels, per_pixel);
  f.geometry = saturatingAdd(saturatingMul(size.instanced_vertices, kBytesPerVertex),
                             saturatingMul(size.triangles, kBytesPerTriangle));
  f.lights = saturatingMul(size.lights, kBytesPerLight);
  return f;
}

Status checkFrameBudget(const FrameSize& size, uint64_t budget_bytes, const std::string& what) {
  const uint64_t budget = resolveMemoryBudget(budget_bytes);
  const FrameFootprint f = estimateFrame(size);
  const uint64_t total = saturatingAdd(saturatingAdd(f.pixels, f.geometry), f.lights);
  if (total <= budget) return {};
  return makeError(ErrorKind::Resource,
                   (what.empty() ? std::string() : what + ": ") + "the frame needs about " +
                       mib(total) + " (" + std::to_string(size.width) + "x" +
                       std::to_string(size.height) + " pixels: " + mib(f.pixels) + ", " +
                       std::to_string(size.triangles) + " triangles: " + mib(f.geometry) + ", " +
                       std::to_string(size.lights) + " lights: " + mib(f.lights) +
                       "), over the memory budget of " + mib(budget));
}

Status checkFrameBudget(const Scene& scene, const RenderSettings& settings,
                        const std::string& what) {
  FrameSize size;
  size.per_pixel_coefficients = settings.per_pixel_coefficients;
  for (const MeshInstance& inst : scene.instances) {
    if (inst.mesh >= scene.meshes.size()) continue;  // validateScene reports it
    const Mesh& mesh = scene.meshes[inst.mesh];
    size.instanced_vertices = saturatingAdd(size.instanced_vertices, mesh.positions.size());
    size.triangles = saturatingAdd(size.triangles, mesh.triangleCount());
    size.per_pixel_coefficients = size.per_pixel_coefficients || !mesh.colors.empty();
  }
  for (const Material& m : scene.materials)
    size.per_pixel_coefficients = size.per_pixel_coefficients || m.textured();
  size.lights = scene.lights.size() + 1;  // the default rig may add one
  size.variants = settings.variants.size();
  for (ShadingVariant v : settings.variants) size.gouraud = size.gouraud || v == ShadingVariant::Gouraud;

  const std::optional<Camera>& chosen = settings.camera ? settings.camera : scene.camera;
  Camera camera = chosen ? *chosen : defaultCamera(sceneBounds(scene));
  Expected<ImageSize> image = resolveImageSize(settings.width, settings.height, &camera);
  if (!image) return {};  // render() reports the bad size itself
  size.width = image->width;
  size.height = image->height;
  return checkFrameBudget(size, settings.memory_budget, what);
}

}  // namespace tessera
