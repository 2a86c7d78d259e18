#include "lighting/cull.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>

#include <tbb/parallel_for.h>

#include "core/task_handoff.h"
#include "lighting/cull_kernels.h"

namespace tessera {
namespace {

// Lights are binned in chunks, in parallel. The chunking depends on the
// light count only (never on the thread count), so the lists do not either.
// Enough chunks that a few thousand lights keep both threads busy, few
// enough that the per-chunk bookkeeping (a counter per tile, merged per
// tile) stays small next to the binning.
constexpr size_t kMaxLightChunks = 16;
constexpr size_t kMinLightsPerChunk = 256;

size_t lightsPerChunk(size_t n) {
  return std::max(kMinLightsPerChunk, (n + kMaxLightChunks - 1) / kMaxLightChunks);
}

// Room for `extra` more pairs past the `used` ones of a chunk's array,
// growing geometrically and keeping them; the array's size becomes
// used + extra until the caller trims it to what was written.
void makeRoom(LargeArray<uint32_t>& a, size_t used, size_t extra) {
  a.resizeForOverwrite(used);
  if (used + extra > a.capacity()) a.reserve(std::max(2 * a.capacity(), used + extra));
  a.resizeForOverwrite(used + extra);
}

// The bounds as arrays, for the kernels' row loads, into the scratch.
TileBoundsView boundsArrays(const std::vector<TileDepthBounds>& bounds, int tiles_x,
                            LightBinScratch& s) {
  const size_t n = bounds.size();
  s.z_min.resizeForOverwrite(n);
  s.z_max.resizeForOverwrite(n);
  s.slice_scale.resizeForOverwrite(n);
  s.slice_mask.resizeForOverwrite(n);
  for (size_t t = 0; t < n; ++t) {
    s.z_min[t] = bounds[t].z_min;
    s.z_max[t] = bounds[t].z_max;
    s.slice_scale[t] = bounds[t].slice_scale;
    s.slice_mask[t] = bounds[t].slice_mask;
  }
  return TileBoundsView{s.z_min.data(), s.z_max.data(), s.slice_scale.data(),
                        s.slice_mask.data(), tiles_x};
}

RectCamera rectCamera(const FrameCamera& cam, const LightingTileGrid& grid) {
  RectCamera rc{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) rc.view[r][c] = cam.world_to_view[c][r];  // GLM: [column][row]
  }
  rc.width = float(cam.width);
  rc.height = float(cam.height);
  rc.last_x = float(grid.width - 1);
  rc.last_y = float(grid.height - 1);
  rc.x_scale = float(0.5 * cam.width / cam.half_width);
  rc.y_scale = float(0.5 * cam.height / cam.half_height);
  rc.tile = float(grid.tile);
  rc.orthographic = cam.camera.projection == ProjectionType::Orthographic;
  return rc;
}

// lights[0, count) as a batch of bounding spheres; unused lanes hold a
// point at the origin.
void loadSpheres(const PreparedLight* lights, int count, LightSpheres& s) {
  for (int k = 0; k < kRectBatch; ++k) {
    LightBound b{Vec3(0.0f), 0.0f};
    if (k < count) b = lightBound(lights[k]);
    s.x[k] = b.centre.x;
    s.y[k] = b.centre.y;
    s.z[k] = b.centre.z;
    s.radius[k] = b.radius;
  }
}

LightRect rectOf(const LightRects& r, int k) {
  return LightRect{r.tx0[k], r.ty0[k], r.tx1[k], r.ty1[k], r.lo[k], r.hi[k]};
}

}  // namespace

std::string_view cullingName(CullingMode mode) {
  switch (mode) {
    case CullingMode::None: return "none";
    case CullingMode::Tiles: return "tiles";
    case CullingMode::Clusters: return "clusters";
  }
  return "?";
}

std::optional<CullingMode> parseCulling(std::string_view name) {
  for (CullingMode m : {CullingMode::None, CullingMode::Tiles, CullingMode::Clusters}) {
    if (cullingName(m) == name) return m;
  }
  return std::nullopt;
}

LightBound lightBound(const PreparedLight& l) {
  if (l.type == LightType::Distant) return LightBound{Vec3(0.0f), kInfinity};
  LightBound point{l.position, l.radius};
  if (l.type != LightType::Spot || !std::isfinite(l.radius)) return point;
  // The spherical sector of the cone (apex q, axis s, half angle theta_o, radius R).
  const float cos_o = l.cos_outer;
  if (cos_o <= 0.0f) return point;  // theta_o >= 90 degrees
  const float R = l.radius;
  LightBound cone;
  if (cos_o >= 0.70710678f) {  // theta_o <= 45 degrees: through the apex and the rim
    cone.radius = R / (2.0f * cos_o);
    cone.centre = l.position + l.direction * cone.radius;
  } else {  // centred on the rim circle
    cone.radius = R * std::sqrt(std::max(0.0f, 1.0f - cos_o * cos_o));
    cone.centre = l.position + l.direction * (R * cos_o);
  }
  cone.radius *= 1.0001f;  // float rounding of the centre must not shrink the bound
  return cone.radius < point.radius ? cone : point;
}

std::optional<LightRect> lightTileRect(const PreparedLight& light, const FrameCamera& camera,
                                       const LightingTileGrid& grid, KernelIsa isa) {
  LightSpheres spheres;
  loadSpheres(&light, 1, spheres);
  LightRects rects;
  cullKernels(isa).light_rects(rectCamera(camera, grid), spheres, rects);
  if (!(rects.visible & 1u)) return std::nullopt;
  return rectOf(rects, 0);
}

TileLightLists buildTileLightLists(const LightSet& set, const FrameCamera& camera,
                                   const LightingTileGrid& grid,
                                   const std::vector<TileDepthBounds>& bounds, CullingMode mode,
                                   KernelIsa isa) {
  TileLightLists out;
  buildTileLightLists(set, camera, grid, bounds, mode, isa, out);
  return out;
}

void buildTileLightLists(const LightSet& set, const FrameCamera& camera,
                         const LightingTileGrid& grid, const std::vector<TileDepthBounds>& bounds,
                         CullingMode mode, KernelIsa isa, TileLightLists& out) {
  const size_t n = set.lights.size();
  if (mode == CullingMode::None) {
    out.offsets.clear();
    out.lights.resizeForOverwrite(n);
    std::iota(out.lights.begin(), out.lights.end(), 0u);
    return;
  }
  const size_t tiles = size_t(grid.count());
  const size_t per_chunk = lightsPerChunk(n);
  const size_t chunk_count = (n + per_chunk - 1) / per_chunk;
  std::vector<LightBinScratch::Chunk>& chunks = out.scratch.chunks;
  if (chunks.size() < chunk_count) chunks.resize(chunk_count);  // kept: their arrays too
  const TileBoundsView view = boundsArrays(bounds, grid.tiles_x, out.scratch);
  const CullKernels& kernel = cullKernels(isa);
  const auto bin = mode == CullingMode::Clusters ? kernel.bin_light_clusters : kernel.bin_light;
  const RectCamera rect_camera = rectCamera(camera, grid);
  // The chunks' data crosses threads twice (core/task_handoff.h).
  TaskHandoff binning, scattering;

  binning.beforeTasks();
  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    binning.taskBegins();
    LightBinScratch::Chunk& bins = chunks[c];
    bins.per_tile.assign(tiles, 0);
    const size_t first = c * per_chunk, last = std::min(n, first + per_chunk);
    size_t size = 0;  // pairs so far
    // Lights touch a few tiles each; grows past that.
    makeRoom(bins.tiles, 0, 8 * (last - first));
    makeRoom(bins.lights, 0, 8 * (last - first));
    LightSpheres spheres;
    LightRects rects;
    for (size_t i0 = first; i0 < last; i0 += kRectBatch) {
      const int count = int(std::min<size_t>(kRectBatch, last - i0));
      loadSpheres(set.lights.data() + i0, count, spheres);
      kernel.light_rects(rect_camera, spheres, rects);
      // The batch's visible lights, in ascending order.
      for (uint32_t todo = rects.visible & ((1u << count) - 1u); todo; todo &= todo - 1u) {
        const int k = std::countr_zero(todo);
        const LightRect rect = rectOf(rects, k);
        const size_t room =
            size_t(rect.tx1 - rect.tx0 + 1) * size_t(rect.ty1 - rect.ty0 + 1) + kBinSlack;
        if (size + room > bins.tiles.size()) {
          makeRoom(bins.tiles, size, room);
          makeRoom(bins.lights, size, room);
        }
        size += bin(view, rect, uint32_t(i0) + uint32_t(k), bins.tiles.data() + size,
                    bins.lights.data() + size, bins.per_tile.data());
      }
    }
    bins.tiles.resizeForOverwrite(size);  // the pairs written; the capacity stays
    bins.lights.resizeForOverwrite(size);
    binning.taskEnds();
  });
  binning.afterTasks();

  // Each tile's list is its lights from chunk 0, then chunk 1, ...: every
  // chunk's count per tile becomes the slot its first light goes to. One
  // serial pass (tiles x chunks additions, ~0.1 ms at most): two parallel
  // ones cost more in waking the other thread than they saved.
  out.offsets.resizeForOverwrite(tiles + 1);  // every entry written below
  uint32_t slot = 0;
  for (size_t t = 0; t < tiles; ++t) {
    out.offsets[t] = slot;
    for (size_t c = 0; c < chunk_count; ++c)
      slot += std::exchange(chunks[c].per_tile[t], slot);
  }
  out.offsets[tiles] = slot;
  out.lights.resizeForOverwrite(out.offsets[tiles]);  // every entry scattered below
  // Each chunk scatters its pairs, in light order: the lists stay ascending.
  scattering.beforeTasks();
  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    scattering.taskBegins();
    LightBinScratch::Chunk& bins = chunks[c];
    uint32_t* const next = bins.per_tile.data();
    for (size_t k = 0; k < bins.tiles.size(); ++k) out.lights[next[bins.tiles[k]]++] = bins.lights[k];
    scattering.taskEnds();
  });
  scattering.afterTasks();
}

}  // namespace tessera
