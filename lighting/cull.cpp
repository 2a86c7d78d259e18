#include "lighting/cull.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <tbb/parallel_for.h>

#include "gbuffer/tile_divider.h"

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

struct ChunkLists {
  std::vector<uint32_t> offsets;  // tiles + 1
  std::vector<uint32_t> lights;
};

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

TileLightLists buildTileLightLists(const LightSet& set, const FrameCamera& camera,
                                   const LightingTileGrid& grid,
                                   const std::vector<TileDepthBounds>& bounds, CullingMode mode) {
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
  std::vector<ChunkLists> chunks(chunk_count);
  const raster::TileDivider tile_of(grid.tile);

  tbb::parallel_for(size_t(0), chunk_count, [&](size_t c) {
    struct Pair {
      uint32_t tile, light;
    };
    std::vector<Pair> pairs;
    const size_t first = c * per_chunk, last = std::min(n, first + per_chunk);
    pairs.reserve(8 * (last - first));  // lights touch a few tiles each; grows past that
    for (size_t i = first; i < last; ++i) {
      const LightBound b = lightBound(set.lights[i]);
      int tx0 = 0, ty0 = 0, tx1 = grid.tiles_x - 1, ty1 = grid.tiles_y - 1;
      float lo = -kInfinity, hi = kInfinity;
      if (std::isfinite(b.radius)) {
        const Vec3 cv = Vec3(camera.world_to_view * Vec4(b.centre, 1.0f));
        PixelRect r;
        if (!screenRect(camera, cv, double(b.radius), r)) continue;
        // screenRect guarantees overlap with the image; clamp before converting.
        tx0 = int(tile_of(int32_t(std::max(r.x0, 0.0))));
        ty0 = int(tile_of(int32_t(std::max(r.y0, 0.0))));
        tx1 = int(tile_of(int32_t(std::min(r.x1, grid.width - 1.0))));
        ty1 = int(tile_of(int32_t(std::min(r.y1, grid.height - 1.0))));
        const float depth = -cv.z;  // view depth along the camera's forward axis
        lo = depth - b.radius;
        hi = depth + b.radius;
      }
      for (int ty = ty0; ty <= ty1; ++ty) {
        for (int tx = tx0; tx <= tx1; ++tx) {
          const size_t t = size_t(ty) * size_t(grid.tiles_x) + size_t(tx);
          const TileDepthBounds& tb = bounds[t];
          if (tb.empty() || hi < tb.z_min || lo > tb.z_max) continue;
          if (mode == CullingMode::Clusters && !(tb.sliceMask(lo, hi) & tb.slice_mask)) continue;
          pairs.push_back(Pair{uint32_t(t), uint32_t(i)});
        }
      }
    }
    // Counting sort by tile; stable, so each tile's lights stay ascending.
    ChunkLists& cl = chunks[c];
    cl.offsets.assign(tiles + 1, 0);
    for (const Pair& p : pairs) ++cl.offsets[p.tile + 1];
    for (size_t t = 0; t < tiles; ++t) cl.offsets[t + 1] += cl.offsets[t];
    cl.lights.resize(pairs.size());
    std::vector<uint32_t> cursor(cl.offsets.begin(), cl.offsets.end() - 1);
    for (const Pair& p : pairs) cl.lights[cursor[p.tile]++] = p.light;
  });

  // Merge the chunks tile by tile, in chunk order.
  out.offsets.assign(tiles + 1, 0);
  tbb::parallel_for(size_t(0), tiles, [&](size_t t) {
    uint32_t count = 0;
    for (const ChunkLists& cl : chunks) count += cl.offsets[t + 1] - cl.offsets[t];
    out.offsets[t + 1] = count;
  });
  for (size_t t = 0; t < tiles; ++t) out.offsets[t + 1] += out.offsets[t];
  out.lights.resize(out.offsets[tiles]);
  tbb::parallel_for(size_t(0), tiles, [&](size_t t) {
    uint32_t* dst = out.lights.data() + out.offsets[t];
    for (const ChunkLists& cl : chunks) {
      dst = std::copy(cl.lights.begin() + cl.offsets[t], cl.lights.begin() + cl.offsets[t + 1], dst);
    }
  });
  return out;
}

}  // namespace tessera
