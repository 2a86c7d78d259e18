// The tile walk, once for every instruction set: each of
// raster_tile_{scalar,avx2,avx512}.cpp defines TESSERA_RASTER_NS and V, then
// includes this file. See gbuffer/raster_kernel.h for the walk.
//
// Per-pixel edge functions. setup.h's edge function at the sample of pixel
// (X, Y), p = 256 (X, Y) + 128, is
//   E = dx (p.y - y_i) - dy (p.x - x_i) + bias = 256 (dx Y - dy X) + C,
//   C = dx (128 - y_i) - dy (128 - x_i) + bias,
// and E >= 0 exactly when e = dx Y - dy X + floor(C / 256) >= 0. So e steps
// by dx per row and -dy per pixel, both under 2^24 inside the guard band
// (gbuffer/limits.h): over a block of n <= 16 pixels an edge that crosses
// it takes values within (n - 1)(|dx| + |dy|) < 2^30 of zero, and the lanes
// of one vector reach at most 15 |dy| < 2^28 further: int32 is exact.
//
// Depth is computed per pixel with the reference's float expression,
// operation for operation (this file is compiled with -ffp-contract=off),
// so the depth plane is bit-identical to the reference walk's.

namespace tessera::raster::TESSERA_RASTER_NS {
namespace {

using F = typename V::F;
using I = typename V::I;

constexpr int kBlock = V::kWidth >= 16 ? 16 : 8;

// Local min/max rather than the standard library's: an inline template
// compiled here with wider instructions must not be what the linker keeps
// for other files.
template <class T> inline T lesser(T a, T b) { return b < a ? b : a; }
template <class T> inline T greater(T a, T b) { return a < b ? b : a; }

struct Edge {
  int64_t c;  // e at pixel (0, 0)
  int64_t a;  // per row: dx
  int64_t b;  // per pixel: -dy
};

inline uint32_t lowBits(int n) { return n >= 32 ? 0xFFFFFFFFu : (1u << n) - 1u; }

// The depth test over one row segment of up to V::kWidth pixels whose
// coverage is `inside`; returns the samples inside.
inline uint32_t depthTest(float* depth_row, uint32_t* vis_row, uint32_t inside, F z, I vis) {
  const F d = V::loadMasked(depth_row, inside);
  const uint32_t pass = V::maskBits(V::gt(z, d)) & inside;
  if (pass) {
    V::storeMasked(depth_row, pass, z);
    V::storeMaskedI(vis_row, pass, vis);
  }
  return uint32_t(__builtin_popcount(inside));
}

uint64_t walkTriangle(const TriangleSetup& s, const TileRect& rect, float* depth,
                      uint32_t* visibility, int width) {
  const int x_begin = greater(s.min_x, rect.x0), x_end = lesser(s.max_x + 1, rect.x1);
  const int y_begin = greater(s.min_y, rect.y0), y_end = lesser(s.max_y + 1, rect.y1);
  if (x_begin >= x_end || y_begin >= y_end) return 0;

  Edge edge[3];
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int64_t dx = int64_t(s.x[j]) - s.x[i], dy = int64_t(s.y[j]) - s.y[i];
    const int64_t c = dx * (kSubpixelScale / 2 - s.y[i]) - dy * (kSubpixelScale / 2 - s.x[i]) +
                      s.bias[i];
    edge[i] = Edge{c >> kSubpixelBits, dx, -dy};  // >> is floor division (C++20)
  }

  const I lane = V::laneIndex();
  const I vis = V::set1I(int32_t(s.visibility));
  const F half = V::set1(0.5f), x0f = V::set1(s.x0f), ddx = V::set1(s.depth_dx);
  const F depth0 = V::set1(s.depth0), ddy = V::set1(s.depth_dy);
  uint64_t fragments = 0;

  for (int by = y_begin; by < y_end; by += kBlock) {
    const int ry1 = lesser(by + kBlock, y_end);
    for (int bx = x_begin; bx < x_end; bx += kBlock) {
      const int rx1 = lesser(bx + kBlock, x_end);
      const int64_t w = rx1 - 1 - bx, h = ry1 - 1 - by;
      // Classify the block [bx, rx1) x [by, ry1) against each edge at its corners.
      int64_t corner[3];
      bool crossing[3];
      bool outside = false, any_crossing = false;
      for (int i = 0; i < 3; ++i) {
        const Edge& e = edge[i];
        corner[i] = e.c + e.a * by + e.b * bx;
        const int64_t lo = corner[i] + lesser<int64_t>(0, e.b) * w + lesser<int64_t>(0, e.a) * h;
        const int64_t hi = corner[i] + greater<int64_t>(0, e.b) * w + greater<int64_t>(0, e.a) * h;
        outside |= hi < 0;
        crossing[i] = lo < 0;
        any_crossing |= crossing[i];
      }
      if (outside) continue;

      for (int x = bx; x < rx1; x += V::kWidth) {
        const uint32_t valid = lowBits(lesser(rx1 - x, V::kWidth));
        // The reference's depth0 + ddx (x + 0.5 - x0), once per column of lanes.
        const F zx = depth0 + ddx * ((V::toFloat(V::addI(V::set1I(x), lane)) + half) - x0f);
        if (!any_crossing) {  // trivially covered: the depth test only
          for (int y = by; y < ry1; ++y) {
            const size_t row = size_t(y) * size_t(width) + size_t(x);
            const F z = zx + ddy * V::set1(float(y) + 0.5f - s.y0f);
            fragments += depthTest(depth + row, visibility + row, valid, z, vis);
          }
          continue;
        }
        // The crossing edges per lane; an edge that does not cross stays 0.
        I e[3], step[3];
        for (int i = 0; i < 3; ++i) {
          if (crossing[i]) {
            const int64_t start = corner[i] + edge[i].b * (x - bx);
            e[i] = V::addI(V::set1I(int32_t(start)), V::mulI(lane, V::set1I(int32_t(edge[i].b))));
            step[i] = V::set1I(int32_t(edge[i].a));
          } else {
            e[i] = V::set1I(0);
            step[i] = V::set1I(0);
          }
        }
        for (int y = by; y < ry1; ++y) {
          const uint32_t inside = ~V::signBits(V::orI(V::orI(e[0], e[1]), e[2])) & valid;
          if (inside) {
            const size_t row = size_t(y) * size_t(width) + size_t(x);
            const F z = zx + ddy * V::set1(float(y) + 0.5f - s.y0f);
            fragments += depthTest(depth + row, visibility + row, inside, z, vis);
          }
          for (int i = 0; i < 3; ++i) e[i] = V::addI(e[i], step[i]);
        }
      }
    }
  }
  return fragments;
}

}  // namespace

uint64_t rasterTriangles(const TriangleSetup* setups, const uint32_t* entries, size_t count,
                         const TileRect& rect, float* depth, uint32_t* visibility, int width) {
  // A tile's setups are scattered through its chunk's array (they are in
  // draw order over the whole image), so each one is a cache miss unless it
  // is asked for ahead of use. 72 bytes can straddle two lines.
  constexpr size_t kAhead = 8;
  uint64_t fragments = 0;
  for (size_t k = 0; k < count; ++k) {
    if (k + kAhead < count) {
      const char* next = reinterpret_cast<const char*>(setups + entries[k + kAhead]);
      __builtin_prefetch(next);
      __builtin_prefetch(next + sizeof(TriangleSetup) - 1);
    }
    fragments += walkTriangle(setups[entries[k]], rect, depth, visibility, width);
  }
  return fragments;
}

}  // namespace tessera::raster::TESSERA_RASTER_NS
