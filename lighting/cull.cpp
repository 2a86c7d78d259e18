#include "lighting/cull.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <utility>

#include <tbb/parallel_for.h>

#include "gbuffer/tile_divider.h"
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

struct PixelRect {
  double x0, y0, x1, y1;  // pixels, inclusive bounds of where the sphere can project
};

// Screen bound of one axis of a view-space sphere under perspective: the
// tangent lines x = t * depth from the eye, t = (c d +- r sqrt(c^2 + d^2 - r^2)) / (d^2 - r^2).
void tangentRange(double c, double d, double r, double& lo, double& hi) {
  const double den = d * d - r * r;
  const double root = r * std::sqrt(std::max(c * c + den, 0.0));
  lo = (c * d - root) / den;
  hi = (c * d + root) / den;
}

// False when the sphere cannot be seen at all.
bool screenRect(const FrameCamera& cam, const Vec3& centre_view, double r, PixelRect& rect) {
  const double w = cam.width, h = cam.height;
  const double c_x = centre_view.x, c_y = centre_view.y, d = -double(centre_view.z);
  double nx0, nx1, ny0, ny1;  // NDC
  if (cam.camera.projection == ProjectionType::Orthographic) {
    nx0 = (c_x - r) / cam.half_width;
    nx1 = (c_x + r) / cam.half_width;
    ny0 = (c_y - r) / cam.half_height;
    ny1 = (c_y + r) / cam.half_height;
  } else {
    if (d + r <= 0.0) return false;  // wholly behind the eye
    if (d - r <= 1e-6 * std::max(r, 1.0)) {
      rect = PixelRect{0.0, 0.0, w - 1.0, h - 1.0};  // reaches the eye plane: anywhere
      return true;
    }
    tangentRange(c_x, d, r, nx0, nx1);
    tangentRange(c_y, d, r, ny0, ny1);
    nx0 /= cam.half_width;
    nx1 /= cam.half_width;
    ny0 /= cam.half_height;
    ny1 /= cam.half_height;
  }
  // One pixel of padding absorbs the rounding of the bound itself.
  rect.x0 = (nx0 + 1.0) * 0.5 * w - 1.0;
  rect.x1 = (nx1 + 1.0) * 0.5 * w + 1.0;
  rect.y0 = (1.0 - ny1) * 0.5 * h - 1.0;
  rect.y1 = (1.0 - ny0) * 0.5 * h + 1.0;
  if (!(rect.x0 <= rect.x1 && rect.y0 <= rect.y1)) {  // NaN from a degenerate camera
    rect = PixelRect{0.0, 0.0, w - 1.0, h - 1.0};     // conservative: anywhere
    return true;
  }
  return rect.x1 >= 0.0 && rect.y1 >= 0.0 && rect.x0 <= w - 1.0 && rect.y0 <= h - 1.0;
}

// One chunk of lights binned: its (tile, light) pairs in light order, as
// two arrays, and per tile how many (then, after the prefix sums, where the
// chunk's first light of that tile goes in the final list).
struct ChunkBins {
  std::unique_ptr<uint32_t[]> tiles, lights;  // uninitialised past size
  size_t size = 0, capacity = 0;
  std::vector<uint32_t> per_tile;

  // Room for `extra` more pairs, growing geometrically.
  void reserve(size_t extra) {
    if (size + extra <= capacity) return;
    capacity = std::max(2 * capacity, size + extra);
    for (std::unique_ptr<uint32_t[]>* a : {&tiles, &lights}) {
      std::unique_ptr<uint32_t[]> grown(new uint32_t[capacity]);
      std::copy(a->get(), a->get() + size, grown.get());
      *a = std::move(grown);
    }
  }
};

// The bounds as arrays, for the kernels' row loads.
struct TileBoundsArrays {
  std::vector<float> z_min, z_max, slice_scale;
  std::vector<uint32_t> slice_mask;
  explicit TileBoundsArrays(const std::vector<TileDepthBounds>& bounds)
      : z_min(bounds.size()), z_max(bounds.size()), slice_scale(bounds.size()),
        slice_mask(bounds.size()) {
    for (size_t t = 0; t < bounds.size(); ++t) {
      z_min[t] = bounds[t].z_min;
      z_max[t] = bounds[t].z_max;
      slice_scale[t] = bounds[t].slice_scale;
      slice_mask[t] = bounds[t].slice_mask;
    }
  }
  TileBoundsView view(int tiles_x) const {
    return TileBoundsView{z_min.data(), z_max.data(), slice_scale.data(), slice_mask.data(),
                          tiles_x};
  }
};

using BinLightFn = size_t (*)(const TileBoundsView&, const LightRect&, uint32_t, uint32_t*,
                              uint32_t*, uint32_t*);

BinLightFn binLightKernel(KernelIsa isa, bool clusters) {
  switch (isa) {
#if TESSERA_HAVE_AVX512
    case KernelIsa::Avx512: return clusters ? cull_avx512::binLightClusters : cull_avx512::binLight;
#endif
#if TESSERA_HAVE_AVX2
    case KernelIsa::Avx2: return clusters ? cull_avx2::binLightClusters : cull_avx2::binLight;
#endif
    default: return clusters ? cull_scalar::binLightClusters : cull_scalar::binLight;
  }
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

namespace {
std::optional<LightRect> tileRectOf(const PreparedLight& light, const FrameCamera& camera,
                                    const LightingTileGrid& grid,
                                    const raster::TileDivider& tile_of) {
  const LightBound b = lightBound(light);
  LightRect rect{0, 0, grid.tiles_x - 1, grid.tiles_y - 1, -kInfinity, kInfinity};
  if (!std::isfinite(b.radius)) return rect;  // distant: everywhere
  const Vec3 cv = Vec3(camera.world_to_view * Vec4(b.centre, 1.0f));
  PixelRect r;
  if (!screenRect(camera, cv, double(b.radius), r)) return std::nullopt;
  // screenRect guarantees overlap with the image; clamp before converting.
  rect.tx0 = int(tile_of(int32_t(std::max(r.x0, 0.0))));
  rect.ty0 = int(tile_of(int32_t(std::max(r.y0, 0.0))));
  rect.tx1 = int(tile_of(int32_t(std::min(r.x1, grid.width - 1.0))));
  rect.ty1 = int(tile_of(int32_t(std::min(r.y1, grid.height - 1.0))));
  const float depth = -cv.z;  // view depth along the camera's forward axis
  rect.lo = depth - b.radius;
  rect.hi = depth + b.radius;
  return rect;
}
}  // namespace

std::optional<LightRect> lightTileRect(const PreparedLight& light, const FrameCamera& camera,
                                       const LightingTileGrid& grid) {
  return tileRectOf(light, camera, grid, raster::TileDivider(grid.tile));
}

TileLightLists buildTileLightLists(const LightSet& set, const FrameCamera& camera,
                                   const LightingTileGrid& grid,
                                   const std::vector<TileDepthBounds>& bounds, CullingMode mode,
                                   KernelIsa isa) {
  TileLightLists out;
  const size_t n = set.lights.size();
  if (mode == CullingMode::None) {
    out.lights.resize(n);
    std::iota(out.lights.begin(), out.lights.end(), 0u);
    return out;
  }
  const size_t tiles = size_t(grid.count());
  const size_t per_chunk = lightsPerChunk(n);
  const size_t chunk_count = (n + per_chunk - 1) / per_chunk;
  std::vector<ChunkBins> chunks(chunk_count);
  const raster::TileDivider tile_of(grid.tile);
  const TileBoundsArrays arrays(bounds);
  const TileBoundsView view = arrays.view(grid.tiles_x);
  const BinLightFn bin = binLightKernel(isa, mode == CullingMode::Clusters);

  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    ChunkBins& bins = chunks[c];
    bins.per_tile.assign(tiles, 0);
    const size_t first = c * per_chunk, last = std::min(n, first + per_chunk);
    bins.reserve(8 * (last - first));  // lights touch a few tiles each; grows past that
    for (size_t i = first; i < last; ++i) {
      const std::optional<LightRect> rect = tileRectOf(set.lights[i], camera, grid, tile_of);
      if (!rect) continue;
      bins.reserve(size_t(rect->tx1 - rect->tx0 + 1) * size_t(rect->ty1 - rect->ty0 + 1) +
                   kBinSlack);
      bins.size += bin(view, *rect, uint32_t(i), bins.tiles.get() + bins.size,
                       bins.lights.get() + bins.size, bins.per_tile.data());
    }
  });

  // Each tile's list is its lights from chunk 0, then chunk 1, ...: every
  // chunk's count per tile becomes the slot its first light goes to. One
  // serial pass (tiles x chunks additions, ~0.1 ms at most): two parallel
  // ones cost more in waking the other thread than they saved.
  out.offsets.resize(tiles + 1);
  uint32_t slot = 0;
  for (size_t t = 0; t < tiles; ++t) {
    out.offsets[t] = slot;
    for (ChunkBins& bins : chunks) slot += std::exchange(bins.per_tile[t], slot);
  }
  out.offsets[tiles] = slot;
  out.lights.resize(out.offsets[tiles]);
  // Each chunk scatters its pairs, in light order: the lists stay ascending.
  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    ChunkBins& bins = chunks[c];
    uint32_t* const next = bins.per_tile.data();
    for (size_t k = 0; k < bins.size; ++k) out.lights[next[bins.tiles[k]]++] = bins.lights[k];
  });
  return out;
}

}  // namespace tessera
