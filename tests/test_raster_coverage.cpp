// Coverage of the rasterizer against a brute-force reference, shared edges,
// back-face culling, depth and determinism of the full pipeline.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/camera.h>
#include <tessera/frame_camera.h>
#include <tessera/material.h>
#include <tessera/math.h>
#include <tessera/renderer.h>
#include <tessera/scene.h>
#include "core/huge_pages.h"
#include "gbuffer/bin.h"
#include "gbuffer/clip.h"
#include "gbuffer/frame_geometry.h"
#include <tessera/gbuffer.h>
#include "gbuffer/gbuffer_pass.h"
#include "gbuffer/limits.h"
#include "gbuffer/raster_tile.h"
#include "gbuffer/resolve.h"
#include "gbuffer/setup.h"
#include "random_triangles.h"

namespace tessera {
namespace {

using raster::SetupResult;
using raster::TriangleSetup;

constexpr int64_t kSub = 256;        // 1/256 pixel
constexpr int64_t kHalf = kSub / 2;  // a pixel centre is at kSub * x + kHalf

struct SubPt {
  int64_t x, y;  // screen space, 1/256 pixel, y down
};

// ---------------------------------------------------------------------------
// Reference: a sample is inside a convex polygon when it is strictly inside
// every edge, or exactly on an edge that is a top edge (horizontal, interior
// below) or a left edge (interior to its right).

// Edge function of a->b at p, scaled so the interior is positive.
int64_t InteriorEdge(const SubPt& a, const SubPt& b, int64_t px, int64_t py, int sign) {
  return sign * ((b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x));
}

bool ReferenceCovers(const std::vector<SubPt>& poly, int64_t px, int64_t py) {
  const size_t n = poly.size();
  int64_t area2 = 0;
  for (size_t i = 0; i < n; ++i) {
    const SubPt& a = poly[i];
    const SubPt& b = poly[(i + 1) % n];
    area2 += a.x * b.y - b.x * a.y;
  }
  if (area2 == 0) return false;
  // The sign that makes the edge functions positive inside.
  const int sign = area2 > 0 ? 1 : -1;
  for (size_t i = 0; i < n; ++i) {
    const SubPt& a = poly[i];
    const SubPt& b = poly[(i + 1) % n];
    if (a.x == b.x && a.y == b.y) continue;
    const int64_t e = InteriorEdge(a, b, px, py, sign);
    if (e > 0) continue;
    if (e < 0) return false;
    // On the edge's line: apply the fill rule from its definition.
    bool top_or_left;
    if (a.y == b.y) {
      top_or_left = InteriorEdge(a, b, a.x, a.y + 1, sign) > 0;  // interior below
    } else {
      top_or_left = InteriorEdge(a, b, a.x + 1, a.y, sign) > 0;  // interior to the right
    }
    if (!top_or_left) return false;
  }
  return true;
}

std::vector<uint8_t> ReferenceMask(const std::vector<SubPt>& poly, int w, int h) {
  std::vector<uint8_t> mask(size_t(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      mask[size_t(y) * w + x] = ReferenceCovers(poly, kSub * x + kHalf, kSub * y + kHalf);
    }
  }
  return mask;
}

// ---------------------------------------------------------------------------
// The real path: clip-space vertices with w = 1 chosen so that setup snaps
// them to exactly the intended 1/256 grid point (w, h powers of two).

Vec4 ToClip(const SubPt& p, int w, int h, float z = 0.5f) {
  const double x = 2.0 * double(p.x) / double(kSub * w) - 1.0;
  const double y = 1.0 - 2.0 * double(p.y) / double(kSub * h);
  EXPECT_EQ(double(float(x)), x) << "test vertex not exactly representable";
  EXPECT_EQ(double(float(y)), y) << "test vertex not exactly representable";
  return Vec4(float(x), float(y), z, 1.0f);
}

void ClearCoverage(GBuffer& gb) {
  std::fill(gb.depth.begin(), gb.depth.end(), -1.0f);
  std::fill(gb.visibility.begin(), gb.visibility.end(), kNoPrimitive);
}

// Sets up tri (cull off) and rasterizes it tile by tile into gb.
SetupResult RasterReal(const SubPt tri[3], int w, int h, int tile, GBuffer& gb,
                       uint32_t primitive = 7) {
  const Vec4 v[3] = {ToClip(tri[0], w, h), ToClip(tri[1], w, h), ToClip(tri[2], w, h)};
  TriangleSetup s;
  const SetupResult r = raster::setupTriangle(v, w, h, false, primitive, s);
  if (r != SetupResult::Ok) return r;
  for (int y0 = 0; y0 < h; y0 += tile) {
    for (int x0 = 0; x0 < w; x0 += tile) {
      raster::rasterTriangle(
          s, raster::TileRect{x0, y0, std::min(w, x0 + tile), std::min(h, y0 + tile)}, gb);
    }
  }
  return r;
}

std::string TriString(const SubPt t[3]) {
  std::ostringstream os;
  for (int i = 0; i < 3; ++i) {
    os << "(" << t[i].x << "/256, " << t[i].y << "/256) ";
  }
  return os.str();
}

// Random triangles of many kinds, in 1/256 pixel units, either orientation.
class TriangleGenerator {
 public:
  TriangleGenerator(int w, int h, uint32_t seed) : w_(w), h_(h), rng_(seed) {}

  void Next(SubPt t[3]) {
    const int kind = Uniform(0, 8);
    const int64_t W = kSub * w_, H = kSub * h_;
    switch (kind) {
      case 0:  // anywhere, partly off the image
        for (int i = 0; i < 3; ++i) t[i] = {Uniform(-W / 2, W + W / 2), Uniform(-H / 2, H + H / 2)};
        break;
      case 1: {  // small, a few sub-pixels to a few pixels
        const int64_t r = Uniform(1, 4) == 1 ? Uniform(1, 64) : Uniform(64, 4 * kSub);
        const SubPt c{Uniform(0, W), Uniform(0, H)};
        for (int i = 0; i < 3; ++i) t[i] = {c.x + Uniform(-r, r), c.y + Uniform(-r, r)};
        break;
      }
      case 2:  // vertices on pixel centres
        for (int i = 0; i < 3; ++i) {
          t[i] = {kSub * Uniform(-2, w_ + 1) + kHalf, kSub * Uniform(-2, h_ + 1) + kHalf};
        }
        break;
      case 3:  // half-pixel grid: edges through centres, many axis-aligned
        for (int i = 0; i < 3; ++i) {
          t[i] = {kHalf * Uniform(-2, 2 * w_ + 2), kHalf * Uniform(-2, 2 * h_ + 2)};
        }
        if (Uniform(0, 1)) t[1].x = t[0].x;
        if (Uniform(0, 1)) t[2].y = t[Uniform(0, 1)].y;
        break;
      case 4: {  // right isosceles: axis-aligned legs and a 45-degree edge
        const int64_t step = Uniform(0, 1) ? kHalf : Uniform(1, kSub);
        const SubPt c{kHalf * Uniform(0, 2 * w_), kHalf * Uniform(0, 2 * h_)};
        const int64_t lx = step * Uniform(1, 2 * w_) * (Uniform(0, 1) ? 1 : -1);
        const int64_t ly = std::abs(lx) * (Uniform(0, 1) ? 1 : -1);
        t[0] = c;
        t[1] = {c.x + lx, c.y};
        t[2] = {c.x, c.y + ly};
        if (Uniform(0, 1)) t[2] = {c.x + lx, c.y + ly};  // hypotenuse from c
        break;
      }
      case 5: {  // slivers: third vertex close to the line through the others
        t[0] = {Uniform(-W / 4, W + W / 4), Uniform(-H / 4, H + H / 4)};
        t[1] = {Uniform(-W / 4, W + W / 4), Uniform(-H / 4, H + H / 4)};
        const int64_t num = Uniform(0, 1024);
        t[2] = {t[0].x + (t[1].x - t[0].x) * num / 1024 + Uniform(-3, 3),
                t[0].y + (t[1].y - t[0].y) * num / 1024 + Uniform(-3, 3)};
        break;
      }
      case 6:  // huge, covering most of the image
        for (int i = 0; i < 3; ++i) t[i] = {Uniform(-2 * W, 3 * W), Uniform(-2 * H, 3 * H)};
        break;
      case 7:  // quarter-pixel grid
        for (int i = 0; i < 3; ++i) {
          t[i] = {64 * Uniform(-4, 4 * w_ + 4), 64 * Uniform(-4, 4 * h_ + 4)};
        }
        break;
      default: {  // 45-degree edges through centres, vertices off-centre
        const SubPt c{kSub * Uniform(0, w_ - 1) + kHalf, kSub * Uniform(0, h_ - 1) + kHalf};
        const int64_t a = Uniform(-4 * kSub, 4 * kSub), b = Uniform(-4 * kSub, 4 * kSub);
        t[0] = {c.x + a, c.y + a};
        t[1] = {c.x + b, c.y - b};
        t[2] = {c.x + Uniform(-8 * kSub, 8 * kSub), c.y + Uniform(-8 * kSub, 8 * kSub)};
        break;
      }
    }
    if (Uniform(0, 1)) std::swap(t[1], t[2]);  // both orientations
  }

 private:
  int64_t Uniform(int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng_);
  }
  int w_, h_;
  std::mt19937 rng_;
};

void CompareRandomTriangles(int w, int h, int count, uint32_t seed) {
  TriangleGenerator gen(w, h, seed);
  std::mt19937 tile_rng(seed + 1);
  const int tiles[] = {8, 16, 64, 1024};
  GBuffer gb;
  gb.allocate(w, h, false);
  int failures = 0;
  for (int n = 0; n < count && failures < 10; ++n) {
    SubPt t[3];
    gen.Next(t);
    ClearCoverage(gb);
    const int tile = tiles[tile_rng() % 4];
    const SetupResult r = RasterReal(t, w, h, tile, gb);
    const std::vector<uint8_t> ref = ReferenceMask({t[0], t[1], t[2]}, w, h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool real = isCovered(gb.visibility[gb.index(x, y)]);
        if (real != bool(ref[size_t(y) * w + x])) {
          ADD_FAILURE() << "triangle " << n << " " << TriString(t) << "image " << w << "x" << h
                        << " tile " << tile << " setup " << int(r) << ": pixel (" << x << ", " << y
                        << ") real " << real << " reference " << int(ref[y * w + x]);
          ++failures;
          y = h;
          break;
        }
      }
    }
  }
}

TEST(RasterCoverage, MatchesReferenceOnRandomTriangles) {
  CompareRandomTriangles(64, 64, 4000, 1234u);
}

TEST(RasterCoverage, MatchesReferenceOnNonSquareImages) {
  CompareRandomTriangles(32, 16, 1500, 99u);
  CompareRandomTriangles(16, 64, 1500, 7u);
}

TEST(RasterCoverage, MatchesReferenceOnHandPickedEdgeCases) {
  constexpr int kW = 16, kH = 16;
  auto c = [](int x, int y) { return SubPt{kSub * x + kHalf, kSub * y + kHalf}; };
  const std::vector<std::vector<SubPt>> cases = {
      {c(2, 2), c(10, 2), c(2, 10)},    // top, left and 45-degree edges through centres
      {c(2, 2), c(2, 10), c(10, 2)},    // same, other orientation
      {c(10, 10), c(2, 10), c(10, 2)},  // bottom and right edges through centres
      {c(3, 3), c(3, 11), c(11, 3)},    // left edge and top edge meeting at a centre
      {c(1, 1), c(14, 1), c(14, 14)},   // upper-right half of a square
      {c(1, 1), c(14, 14), c(1, 14)},   // lower-left half
      {c(5, 5), c(6, 5), c(5, 6)},      // one-pixel triangle: only its top-left vertex
      {c(5, 5), c(5, 6), c(6, 6)},      // one-pixel, lower-left: no top edge
      {{kSub * 4, kSub * 4}, {kSub * 12, kSub * 4}, {kSub * 4, kSub * 12}},  // on pixel corners
  };
  GBuffer gb;
  gb.allocate(kW, kH, false);
  for (size_t k = 0; k < cases.size(); ++k) {
    const SubPt t[3] = {cases[k][0], cases[k][1], cases[k][2]};
    ClearCoverage(gb);
    ASSERT_EQ(RasterReal(t, kW, kH, 8, gb), SetupResult::Ok) << k;
    const std::vector<uint8_t> ref = ReferenceMask(cases[k], kW, kH);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        EXPECT_EQ(isCovered(gb.visibility[gb.index(x, y)]), bool(ref[y * kW + x]))
            << "case " << k << " pixel (" << x << ", " << y << ")";
      }
    }
  }
  // Sanity of the reference itself: a 1-pixel triangle with vertices on
  // centres covers exactly its top-left vertex when that vertex joins a top
  // and a left edge, and nothing when it does not.
  EXPECT_TRUE(ReferenceCovers({c(5, 5), c(6, 5), c(5, 6)}, c(5, 5).x, c(5, 5).y));
  EXPECT_FALSE(ReferenceCovers({c(5, 5), c(6, 5), c(5, 6)}, c(6, 5).x, c(6, 5).y));
  EXPECT_FALSE(ReferenceCovers({c(5, 5), c(6, 5), c(5, 6)}, c(5, 6).x, c(5, 6).y));
  EXPECT_FALSE(ReferenceCovers({c(5, 5), c(5, 6), c(6, 6)}, c(5, 6).x, c(5, 6).y));
}

TEST(RasterCoverage, SnapsVerticesToNearestSubpixel) {
  constexpr int kW = 64, kH = 64;
  // Offsets of +-0.3/256 pixel (exact in float) round back to the grid point.
  const double off = 0.3 / double(kSub);
  const SubPt grid[3] = {{kSub * 10 + 5, kSub * 10 + 9},
                         {kSub * 40 + 77, kSub * 12 + 3},
                         {kSub * 20 + 1, kSub * 50 + 200}};
  const double dx[3] = {off, -off, off}, dy[3] = {-off, off, off};
  Vec4 v[3];
  for (int i = 0; i < 3; ++i) {
    const double px = double(grid[i].x) / kSub + dx[i], py = double(grid[i].y) / kSub + dy[i];
    v[i] = Vec4(float(2.0 * px / kW - 1.0), float(1.0 - 2.0 * py / kH), 0.5f, 1.0f);
  }
  TriangleSetup s;
  ASSERT_EQ(raster::setupTriangle(v, kW, kH, false, 0, s), SetupResult::Ok);
  for (int i = 0; i < 3; ++i) {
    bool found = false;
    for (int k = 0; k < 3; ++k) found |= s.x[k] == grid[i].x && s.y[k] == grid[i].y;
    EXPECT_TRUE(found) << "vertex " << i << " not snapped to (" << grid[i].x << ", " << grid[i].y
                       << ")";
  }
}

TEST(RasterCoverage, ZeroAreaOrSampleFreeTrianglesDrawNothing) {
  constexpr int kW = 16, kH = 16;
  GBuffer gb;
  gb.allocate(kW, kH, false);
  // Collinear, through pixel centres.
  const SubPt line[3] = {
      {kHalf, kHalf}, {kSub * 5 + kHalf, kSub * 5 + kHalf}, {kSub * 9 + kHalf, kSub * 9 + kHalf}};
  EXPECT_EQ(RasterReal(line, kW, kH, 16, gb), SetupResult::Degenerate);
  // Between four sample centres.
  const SubPt tiny[3] = {{kSub * 3 + 140, kSub * 3 + 140},
                         {kSub * 3 + 300, kSub * 3 + 150},
                         {kSub * 3 + 200, kSub * 3 + 300}};
  const SetupResult r = RasterReal(tiny, kW, kH, 16, gb);
  EXPECT_TRUE(r == SetupResult::Empty || r == SetupResult::Ok) << int(r);
  // Entirely left of the image.
  const SubPt left[3] = {{-kSub * 9, 0}, {-kSub, kSub * 8}, {-kSub * 4, kSub * 12}};
  EXPECT_EQ(RasterReal(left, kW, kH, 16, gb), SetupResult::Empty);
  for (uint32_t vis : gb.visibility) EXPECT_FALSE(isCovered(vis));
}

TEST(RasterCoverage, DepthTieKeepsEarlierTriangle) {
  constexpr int kW = 32, kH = 32;
  const SubPt t[3] = {{kSub * 2, kSub * 3}, {kSub * 30, kSub * 5}, {kSub * 9, kSub * 29}};
  GBuffer gb;
  gb.allocate(kW, kH, false);
  ASSERT_EQ(RasterReal(t, kW, kH, 16, gb, 11), SetupResult::Ok);
  ASSERT_EQ(RasterReal(t, kW, kH, 8, gb, 12), SetupResult::Ok);
  int covered = 0;
  for (uint32_t vis : gb.visibility) {
    if (!isCovered(vis)) continue;
    ++covered;
    EXPECT_EQ(primitiveOf(vis), 11u);
  }
  EXPECT_GT(covered, 100);
}

// ---------------------------------------------------------------------------
// Shared edges: each triangle into its own fresh G-buffer, coverage summed.

using Tri = std::array<SubPt, 3>;

std::vector<int> CountCoverage(const std::vector<Tri>& tris, int w, int h) {
  std::vector<int> count(size_t(w) * h, 0);
  for (size_t i = 0; i < tris.size(); ++i) {
    GBuffer gb;
    gb.allocate(w, h, false);
    RasterReal(tris[i].data(), w, h, 16, gb, uint32_t(i));
    for (size_t p = 0; p < count.size(); ++p) count[p] += isCovered(gb.visibility[p]);
  }
  return count;
}

// Pixel centres in [x0, x1) x [y0, y1): the top-left rule on a rectangle.
bool InRect(int x, int y, int64_t x0, int64_t y0, int64_t x1, int64_t y1) {
  const int64_t cx = kSub * x + kHalf, cy = kSub * y + kHalf;
  return cx >= x0 && cx < x1 && cy >= y0 && cy < y1;
}

void ExpectRectCoveredOnce(const std::vector<Tri>& tris, int w, int h, int64_t x0, int64_t y0,
                           int64_t x1, int64_t y1, const std::string& what) {
  const std::vector<int> count = CountCoverage(tris, w, h);
  int failures = 0;
  int covered = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int expected = InRect(x, y, x0, y0, x1, y1) ? 1 : 0;
      covered += expected;
      if (count[size_t(y) * w + x] != expected && failures++ < 8) {
        ADD_FAILURE() << what << ": pixel (" << x << ", " << y << ") covered "
                      << count[size_t(y) * w + x] << " times, expected " << expected;
      }
    }
  }
  EXPECT_GT(covered, 0) << what;
}

TEST(RasterCoverage, TopLeftRuleCoversSharedEdgeOnce) {
  constexpr int kW = 64, kH = 64;
  struct Quad {
    int64_t x0, y0, x1, y1;
  };
  // Corners on pixel centres (diagonals through centres), on pixel corners,
  // and anywhere.
  const Quad quads[] = {
      {kSub * 4 + kHalf, kSub * 5 + kHalf, kSub * 20 + kHalf, kSub * 21 + kHalf},  // 45 degrees
      {kSub * 8 + kHalf, kSub * 3 + kHalf, kSub * 40 + kHalf, kSub * 19 + kHalf},  // slope 1/2
      {kSub * 10, kSub * 10, kSub * 30, kSub * 50},
      {1000, 2001, 9000, 15555},
      {-kSub * 10 + kHalf, kSub * 30 + kHalf, kSub * 70 + kHalf, kSub * 70 + kHalf},  // clipped
  };
  for (const Quad& q : quads) {
    const SubPt a{q.x0, q.y0}, b{q.x1, q.y0}, c{q.x1, q.y1}, d{q.x0, q.y1};
    std::ostringstream what;
    what << "quad " << q.x0 << "," << q.y0 << " - " << q.x1 << "," << q.y1;
    ExpectRectCoveredOnce({{a, b, c}, {a, c, d}}, kW, kH, q.x0, q.y0, q.x1, q.y1,
                          what.str() + " diagonal a-c");
    ExpectRectCoveredOnce({{a, b, d}, {b, c, d}}, kW, kH, q.x0, q.y0, q.x1, q.y1,
                          what.str() + " diagonal b-d");
    ExpectRectCoveredOnce({{a, d, c}, {a, b, c}}, kW, kH, q.x0, q.y0, q.x1, q.y1,
                          what.str() + " mixed orientation");
  }
}

TEST(RasterCoverage, FanAroundPixelCentreCoversEachPixelOnce) {
  constexpr int kW = 64, kH = 64;
  const SubPt centre{kSub * 32 + kHalf, kSub * 32 + kHalf};
  // Eight spokes, axis-aligned and diagonal, through pixel centres: the fan
  // fills the square of side 2R.
  {
    const int64_t r = kSub * 12;
    std::vector<SubPt> ring;
    for (int i = 0; i < 8; ++i) {
      const int dx[] = {1, 1, 0, -1, -1, -1, 0, 1}, dy[] = {0, 1, 1, 1, 0, -1, -1, -1};
      ring.push_back({centre.x + dx[i] * r, centre.y + dy[i] * r});
    }
    std::vector<Tri> fan;
    for (int i = 0; i < 8; ++i) fan.push_back({centre, ring[i], ring[(i + 1) % 8]});
    ExpectRectCoveredOnce(fan, kW, kH, centre.x - r, centre.y - r, centre.x + r, centre.y + r,
                          "8-spoke fan");
  }
  // Random fans: N vertices on a circle (a convex polygon); its coverage by
  // the reference is the expectation.
  std::mt19937 rng(4321u);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 3 + int(rng() % 14);
    const double radius = 5.0 + 25.0 * u01(rng);
    std::vector<SubPt> ring;
    for (int i = 0; i < n; ++i) {
      const double angle = 2.0 * M_PI * (i + 0.4 * u01(rng)) / n;
      ring.push_back({centre.x + std::llround(kSub * radius * std::cos(angle)),
                      centre.y + std::llround(kSub * radius * std::sin(angle))});
    }
    std::vector<Tri> fan;
    for (int i = 0; i < n; ++i) {
      Tri t{centre, ring[i], ring[(i + 1) % n]};
      if (rng() & 1) std::swap(t[1], t[2]);
      fan.push_back(t);
    }
    const std::vector<int> count = CountCoverage(fan, kW, kH);
    const std::vector<uint8_t> expected = ReferenceMask(ring, kW, kH);
    int failures = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const size_t p = size_t(y) * kW + x;
        if (count[p] != expected[p] && failures++ < 8) {
          ADD_FAILURE() << "fan " << trial << " (" << n << " triangles): pixel (" << x << ", " << y
                        << ") covered " << count[p] << " times, expected " << int(expected[p]);
        }
      }
    }
    // The centre sample lies on every spoke and is covered exactly once.
    EXPECT_EQ(count[size_t(32) * kW + 32], 1) << "fan " << trial;
  }
}

TEST(RasterCoverage, JitteredGridMeshCoversRectangleOnce) {
  constexpr int kW = 64, kH = 64;
  std::mt19937 rng(2024u);
  auto uniform = [&](int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng);
  };
  for (int trial = 0; trial < 24; ++trial) {
    // Half the meshes on the half-pixel grid, so edges pass through centres.
    const bool on_half_grid = trial % 2 == 0;
    const int nx = int(uniform(2, 7)), ny = int(uniform(2, 7));
    int64_t cell_x = uniform(3 * kSub, 8 * kSub), cell_y = uniform(3 * kSub, 8 * kSub);
    int64_t x0 = uniform(-2 * kSub, 10 * kSub), y0 = uniform(-2 * kSub, 10 * kSub);
    if (on_half_grid) {
      cell_x = 8 * kSub + kSub * uniform(0, 1);
      cell_y = 8 * kSub + kHalf * uniform(0, 2);
      x0 = kHalf * uniform(-2, 20);
      y0 = kHalf * uniform(-2, 20);
    }
    // Jitter up to an eighth of a cell keeps every triangle positively
    // oriented, so the mesh stays a tiling whatever the diagonals.
    auto jitter = [&](int64_t cell) {
      if (on_half_grid) return kHalf * uniform(-cell / 8 / kHalf, cell / 8 / kHalf);
      return uniform(-cell / 8, cell / 8);
    };
    std::vector<SubPt> grid((nx + 1) * (ny + 1));
    for (int j = 0; j <= ny; ++j) {
      for (int i = 0; i <= nx; ++i) {
        SubPt p{x0 + i * cell_x, y0 + j * cell_y};
        if (i > 0 && i < nx) p.x += jitter(cell_x);  // boundary stays straight
        if (j > 0 && j < ny) p.y += jitter(cell_y);
        grid[j * (nx + 1) + i] = p;
      }
    }
    std::vector<Tri> mesh;
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const SubPt a = grid[j * (nx + 1) + i], b = grid[j * (nx + 1) + i + 1];
        const SubPt d = grid[(j + 1) * (nx + 1) + i], c = grid[(j + 1) * (nx + 1) + i + 1];
        Tri t0{a, b, c}, t1{a, c, d};
        if (rng() & 1) {
          t0 = {a, b, d};
          t1 = {b, c, d};
        }
        if (rng() & 1) std::swap(t0[1], t0[2]);
        if (rng() & 1) std::swap(t1[1], t1[2]);
        mesh.push_back(t0);
        mesh.push_back(t1);
      }
    }
    ExpectRectCoveredOnce(mesh, kW, kH, x0, y0, x0 + nx * cell_x, y0 + ny * cell_y,
                          "grid mesh " + std::to_string(trial));
  }
}

// ---------------------------------------------------------------------------
// Back-face culling.

TEST(RasterCoverage, BackFacesCulledOrDrawnWithBackFaceBit) {
  constexpr int kW = 32, kH = 32;
  const Vec4 ccw[3] = {Vec4(-0.5f, -0.5f, 0.5f, 1.0f), Vec4(0.5f, -0.5f, 0.5f, 1.0f),
                       Vec4(0.0f, 0.5f, 0.5f, 1.0f)};  // counter-clockwise in NDC
  const Vec4 cw[3] = {ccw[0], ccw[2], ccw[1]};
  TriangleSetup s;
  EXPECT_EQ(raster::setupTriangle(cw, kW, kH, true, 3, s), SetupResult::BackFaceCulled);

  ASSERT_EQ(raster::setupTriangle(ccw, kW, kH, true, 3, s), SetupResult::Ok);
  EXPECT_EQ(s.visibility, 3u);
  GBuffer gb;
  gb.allocate(kW, kH, false);
  raster::rasterTriangle(s, raster::TileRect{0, 0, kW, kH}, gb);
  EXPECT_EQ(gb.visibility[gb.index(16, 16)], 3u);

  ASSERT_EQ(raster::setupTriangle(cw, kW, kH, false, 3, s), SetupResult::Ok);
  EXPECT_EQ(s.visibility, 3u | kBackFaceBit);
  gb.allocate(kW, kH, false);
  raster::rasterTriangle(s, raster::TileRect{0, 0, kW, kH}, gb);
  const uint32_t vis = gb.visibility[gb.index(16, 16)];
  EXPECT_TRUE(isCovered(vis));
  EXPECT_TRUE(isBackFace(vis));
  EXPECT_EQ(primitiveOf(vis), 3u);
}

// ---------------------------------------------------------------------------
// Full pipeline: depth, analytic positions, determinism.

constexpr float kYfov = 1.0471975512f;  // 60 degrees
constexpr float kZnear = 0.1f;

Scene MakeScene() {
  Scene scene;
  Camera cam;
  cam.yfov = kYfov;
  cam.znear = kZnear;
  cam.zfar = kInfinity;
  cam.camera_to_world = Mat4(1.0f);
  scene.camera = cam;
  scene.materials.push_back(phongMaterial(Vec3(0.8f), Vec3(0.2f), 16.0f));
  scene.ambient = Vec3(0.1f);
  scene.meshes.emplace_back();
  scene.instances.push_back(MeshInstance{0, Mat4(1.0f)});
  return scene;
}

// Quad p0 p1 p2 p3, counter-clockwise seen from its front.
void AddQuad(Mesh& mesh, Vec3 p0, Vec3 p1, Vec3 p2, Vec3 p3) {
  const Vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  const uint32_t base = uint32_t(mesh.positions.size());
  for (const Vec3& p : {p0, p1, p2, p3}) {
    mesh.positions.push_back(p);
    mesh.normals.push_back(n);
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + i);
}

// Axis-aligned quad facing +Z at depth z, over [x0, x1] x [y0, y1].
void AddFacingQuad(Mesh& mesh, float x0, float y0, float x1, float y1, float z) {
  AddQuad(mesh, Vec3(x0, y0, z), Vec3(x1, y0, z), Vec3(x1, y1, z), Vec3(x0, y1, z));
}

// Unnormalized view-space direction (z = -1) through pixel centre (x, y).
DVec3 PixelRay(int x, int y, int w, int h) {
  const double t = std::tan(double(kYfov) / 2.0);
  const double ndc_x = 2.0 * (x + 0.5) / w - 1.0, ndc_y = 1.0 - 2.0 * (y + 0.5) / h;
  return DVec3(ndc_x * t * double(w) / h, ndc_y * t, -1.0);
}

Frame RenderOrDie(const Scene& scene, int w, int h, int threads = 2, int tile = 64) {
  RenderSettings settings;
  settings.width = w;
  settings.height = h;
  settings.threads = threads;
  settings.tile_size = tile;
  Expected<Frame> frame = render(scene, settings);
  EXPECT_TRUE(frame.ok()) << (frame.ok() ? "" : frame.error().message);
  if (!frame.ok()) return Frame{};
  return std::move(frame.value());
}

TEST(RasterCoverage, NearerQuadWinsRegardlessOfDrawOrder) {
  constexpr int kW = 64, kH = 48;
  struct Rect {
    float x0, y0, x1, y1, z;
  };
  const Rect far_quad{-1.0f, -1.0f, 1.0f, 1.0f, -4.0f};
  const Rect near_quad{-0.3f, -0.4f, 0.6f, 0.5f, -2.0f};
  for (int order = 0; order < 2; ++order) {
    Scene scene = MakeScene();
    const Rect first = order == 0 ? far_quad : near_quad;
    const Rect second = order == 0 ? near_quad : far_quad;
    AddFacingQuad(scene.meshes[0], first.x0, first.y0, first.x1, first.y1, first.z);
    AddFacingQuad(scene.meshes[0], second.x0, second.y0, second.x1, second.y1, second.z);
    const Frame frame = RenderOrDie(scene, kW, kH);
    ASSERT_EQ(frame.gbuffer.width, kW);
    const int near_index = order == 0 ? 1 : 0;  // quad index = primitive / 2
    int near_pixels = 0, far_pixels = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const DVec3 d = PixelRay(x, y, kW, kH);
        // Where the ray meets each quad's plane, and by how far it is inside.
        auto inside = [&](const Rect& r) {
          const double t = -double(r.z), px = d.x * t, py = d.y * t;
          return std::min({px - r.x0, r.x1 - px, py - r.y0, r.y1 - py});
        };
        const double in_near = inside(near_quad), in_far = inside(far_quad);
        if (std::abs(in_near) < 1e-3 || std::abs(in_far) < 1e-3) continue;  // on an edge
        const uint32_t vis = frame.gbuffer.visibility[frame.gbuffer.index(x, y)];
        if (in_near > 0) {
          ++near_pixels;
          ASSERT_TRUE(isCovered(vis)) << x << "," << y;
          EXPECT_EQ(int(primitiveOf(vis) / 2), near_index)
              << "order " << order << " " << x << "," << y;
          EXPECT_NEAR(frame.gbuffer.view_depth[frame.gbuffer.index(x, y)], 2.0f, 2e-4f);
        } else if (in_far > 0) {
          ++far_pixels;
          ASSERT_TRUE(isCovered(vis)) << x << "," << y;
          EXPECT_EQ(int(primitiveOf(vis) / 2), 1 - near_index)
              << "order " << order << " " << x << "," << y;
          EXPECT_NEAR(frame.gbuffer.view_depth[frame.gbuffer.index(x, y)], 4.0f, 4e-4f);
        } else {
          EXPECT_FALSE(isCovered(vis)) << x << "," << y;
        }
      }
    }
    EXPECT_GT(near_pixels, 100);
    EXPECT_GT(far_pixels, 100);
  }
}

TEST(RasterCoverage, DepthAndPositionMatchRayPlaneIntersection) {
  constexpr int kW = 80, kH = 60;
  // Tilted plane 0.5 x - 0.25 y + z = -3, facing the camera.
  auto plane_z = [](float x, float y) { return -3.0f - 0.5f * x + 0.25f * y; };
  Scene scene = MakeScene();
  const float e = 3.0f;
  AddQuad(scene.meshes[0], Vec3(-e, -e, plane_z(-e, -e)), Vec3(e, -e, plane_z(e, -e)),
          Vec3(e, e, plane_z(e, e)), Vec3(-e, e, plane_z(-e, e)));
  const Frame frame = RenderOrDie(scene, kW, kH);
  ASSERT_EQ(frame.gbuffer.width, kW);
  const DVec3 n(0.5, -0.25, 1.0);
  const DVec3 unit_n = glm::normalize(n);
  int checked = 0;
  for (int y = 1; y < kH; y += 3) {
    for (int x = 2; x < kW; x += 5) {
      const DVec3 d = PixelRay(x, y, kW, kH);
      const double t = -3.0 / glm::dot(n, d);
      const DVec3 p = t * d;
      if (std::abs(p.x) > e - 0.05 || std::abs(p.y) > e - 0.05) continue;
      const size_t i = frame.gbuffer.index(x, y);
      ASSERT_TRUE(isCovered(frame.gbuffer.visibility[i])) << x << "," << y;
      ++checked;
      // view depth = -z = t, since d.z = -1. The README promises positions and
      // view depth within 1e-6 of the view distance; 2e-6 allows for the
      // float corners of the quad (rounded to 6e-8 of their coordinates). (Was 1e-4.)
      EXPECT_NEAR(frame.gbuffer.view_depth[i], t, 2e-6 * t) << x << "," << y;
      const Vec3 pos = frame.gbuffer.position.get(i);
      const double scale = glm::length(p);
      EXPECT_NEAR(pos.x, p.x, 2e-6 * scale) << x << "," << y;
      EXPECT_NEAR(pos.y, p.y, 2e-6 * scale) << x << "," << y;
      EXPECT_NEAR(pos.z, p.z, 2e-6 * scale) << x << "," << y;
      // Reversed-Z, infinite far: depth = znear / view depth. The raster's
      // depth comes from the plane through the vertices snapped to 1/256 px,
      // not from the ray: 1e-4 of itself stays.
      EXPECT_NEAR(frame.gbuffer.depth[i], kZnear / t, 1e-4 * kZnear / t) << x << "," << y;
      const Vec3 nrm = frame.gbuffer.normal.get(i);
      EXPECT_NEAR(nrm.x, unit_n.x, 1e-5);
      EXPECT_NEAR(nrm.y, unit_n.y, 1e-5);
      EXPECT_NEAR(nrm.z, unit_n.z, 1e-5);
    }
  }
  EXPECT_GT(checked, 100);
}

Scene RandomScene(int triangles, uint32_t seed) {
  Scene scene = MakeScene();
  addRandomTriangles(scene, triangles, seed);
  return scene;
}

template <class T>
bool SameBits(const Plane<T>& a, const Plane<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

TEST(RasterCoverage, GBufferIsBitIdenticalAcrossThreadsAndTiles) {
  constexpr int kW = 200, kH = 150;
  const Scene scene = RandomScene(6000, 77u);  // more than one binning chunk
  const Frame ref = RenderOrDie(scene, kW, kH, 1, 64);
  ASSERT_EQ(ref.gbuffer.width, kW);
  EXPECT_GT(ref.stats.triangles_drawn, 3000u);
  EXPECT_GT(ref.stats.triangles_clipped, 0u);
  for (int threads : {1, 2, 4}) {
    for (int tile : {16, 32, 64, 128}) {
      const Frame f = RenderOrDie(scene, kW, kH, threads, tile);
      const GBuffer& a = ref.gbuffer;
      const GBuffer& b = f.gbuffer;
      const std::string what = std::to_string(threads) + " threads, tile " + std::to_string(tile);
      EXPECT_TRUE(SameBits(a.depth, b.depth)) << what;
      EXPECT_TRUE(SameBits(a.visibility, b.visibility)) << what;
      EXPECT_TRUE(SameBits(a.view_depth, b.view_depth)) << what;
      EXPECT_TRUE(SameBits(a.position.x, b.position.x) && SameBits(a.position.y, b.position.y) &&
                  SameBits(a.position.z, b.position.z))
          << what;
      EXPECT_TRUE(SameBits(a.normal.x, b.normal.x) && SameBits(a.normal.y, b.normal.y) &&
                  SameBits(a.normal.z, b.normal.z))
          << what;
      EXPECT_EQ(f.stats.triangles_drawn, ref.stats.triangles_drawn) << what;
    }
  }
}

// ---------------------------------------------------------------------------
// Binning against a reference binner: per primitive in draw order, the
// clipper's outcode() loop, clipTriangle and setupTriangle, and every tile
// whose pixels meet the setup's box, tested tile by tile. The fast binner
// (trivial accept, two-pass counting, one-tile shortcut, reused arena) must
// give every tile the same setups, bit for bit, in the same order.

struct BinnedSetup {
  TriangleSetup setup;
  bool operator==(const BinnedSetup& o) const {
    return std::memcmp(&setup, &o.setup, sizeof(TriangleSetup)) == 0;
  }
};

std::vector<std::vector<BinnedSetup>> ReferenceBins(const FrameGeometry& g,
                                                    const raster::TileGrid& grid) {
  const raster::ClipPlanes planes = raster::ClipPlanes::forImage(grid.width, grid.height);
  std::vector<std::vector<BinnedSetup>> tiles(size_t(grid.tileCount()));
  for (size_t prim = 0; prim < g.primitiveCount(); ++prim) {
    const uint32_t* idx = &g.vertices[3 * prim];
    const Vec4 tri[3] = {g.clip[idx[0]], g.clip[idx[1]], g.clip[idx[2]]};
    bool finite = true;
    for (const Vec4& v : tri) finite &= std::isfinite(v.x + v.y + v.z + v.w);
    if (!finite) continue;
    const unsigned c0 = raster::outcode(planes, tri[0]), c1 = raster::outcode(planes, tri[1]),
                   c2 = raster::outcode(planes, tri[2]);
    if (c0 & c1 & c2) continue;
    Vec4 poly[raster::kMaxClippedVertices];
    int n = 3;
    if (c0 | c1 | c2) {
      glm::dvec4 exact[3];
      for (int k = 0; k < 3; ++k)
        exact[k] = g.world_to_clip * glm::dvec4(glm::dvec3(g.world_position[idx[k]]), 1.0);
      n = raster::clipTriangle(planes, exact, poly);
    } else {
      std::copy(tri, tri + 3, poly);
    }
    const bool cull = !g.materials[g.material[prim]].double_sided;
    for (int k = 1; k + 1 < n; ++k) {
      const Vec4 fan[3] = {poly[0], poly[k], poly[k + 1]};
      TriangleSetup s;
      if (raster::setupTriangle(fan, grid.width, grid.height, cull, uint32_t(prim), s) !=
          SetupResult::Ok)
        continue;
      for (int t = 0; t < grid.tileCount(); ++t) {
        const raster::TileRect r = raster::tileRect(grid, t);
        if (s.max_x >= r.x0 && s.min_x < r.x1 && s.max_y >= r.y0 && s.min_y < r.y1)
          tiles[size_t(t)].push_back(BinnedSetup{s});
      }
    }
  }
  return tiles;
}

// Each tile's setups in the order the tile walk sees them.
std::vector<std::vector<BinnedSetup>> TileLists(const raster::BinnedFrame& frame) {
  std::vector<std::vector<BinnedSetup>> tiles(size_t(frame.grid.tileCount()));
  for (const raster::ChunkBins& chunk : frame.chunks) {
    for (int t = 0; t < frame.grid.tileCount(); ++t) {
      for (uint32_t e = chunk.tile_offsets[t]; e < chunk.tile_offsets[t + 1]; ++e)
        tiles[size_t(t)].push_back(BinnedSetup{chunk.setups[chunk.entries[e]]});
    }
  }
  return tiles;
}

FrameGeometry GeometryOf(const Scene& scene, int w, int h) {
  Expected<FrameGeometry> g = buildFrameGeometry(scene, makeFrameCamera(*scene.camera, w, h));
  EXPECT_TRUE(bool(g));
  return std::move(*g);
}

void ExpectSameBins(const std::vector<std::vector<BinnedSetup>>& want,
                    const std::vector<std::vector<BinnedSetup>>& got, const std::string& what) {
  ASSERT_EQ(want.size(), got.size()) << what;
  size_t entries = 0;
  for (size_t t = 0; t < want.size(); ++t) {
    EXPECT_TRUE(want[t] == got[t]) << what << ", tile " << t << ": " << want[t].size()
                                   << " reference setups, " << got[t].size() << " binned";
    entries += want[t].size();
  }
  EXPECT_GT(entries, 0u) << what;
}

TEST(RasterBinning, EveryTileGetsTheReferenceSetupsInDrawOrder) {
  constexpr int kW = 200, kH = 150;
  const Scene scene = RandomScene(9000, 91u);  // three chunks, some clipped, some culled
  const FrameGeometry g = GeometryOf(scene, kW, kH);
  for (int tile : {16, 24, 64, 100, 256}) {
    const raster::TileGrid grid(kW, kH, tile);
    const raster::BinnedFrame frame = raster::binTriangles(g, grid);
    EXPECT_GT(frame.stats.triangles_clipped, 0u);
    EXPECT_GT(frame.stats.triangles_culled, 0u);
    EXPECT_EQ(frame.stats.triangles_in, g.primitiveCount());
    ExpectSameBins(ReferenceBins(g, grid), TileLists(frame), "tile " + std::to_string(tile));
  }
}

TEST(RasterBinning, ReusedArenaBinsLikeAFreshOne) {
  const Scene big = RandomScene(9000, 5u), small = RandomScene(700, 6u);
  const FrameGeometry gb = GeometryOf(big, 200, 150), gs = GeometryOf(small, 90, 70);
  raster::BinnedFrame arena;
  // Big frame, then a smaller frame on another grid, then the big one again.
  const struct {
    const FrameGeometry* g;
    raster::TileGrid grid;
  } frames[] = {{&gb, raster::TileGrid(200, 150, 32)},
                {&gs, raster::TileGrid(90, 70, 16)},
                {&gb, raster::TileGrid(200, 150, 64)}};
  for (const auto& f : frames) {
    raster::binTriangles(*f.g, f.grid, arena);
    const raster::BinnedFrame fresh = raster::binTriangles(*f.g, f.grid);
    ASSERT_EQ(arena.chunks.size(), fresh.chunks.size());
    EXPECT_EQ(arena.stats.triangles_drawn, fresh.stats.triangles_drawn);
    EXPECT_EQ(arena.stats.triangles_outside, fresh.stats.triangles_outside);
    ExpectSameBins(TileLists(fresh), TileLists(arena),
                   "tile " + std::to_string(f.grid.tile_size));
  }
}

// Floors under the camera, each from behind it to far ahead and wider than
// the guard band: every triangle is clipped into a fan of several pieces,
// so the frame makes more setups than it has triangles and the setup store
// (room for one a triangle) runs out. The chunks left without room keep
// their own; the next frame of the scene finds room for all of them.
TEST(RasterBinning, ClippedFansBeyondTheSetupStoreBinLikeTheReference) {
  constexpr int kW = 160, kH = 90;
  Scene scene = MakeScene();
  for (int i = 0; i < 2500; ++i) {  // 5000 triangles: two chunks
    const float y = -0.5f - 0.001f * float(i);
    AddQuad(scene.meshes[0],
            Vec3(-1000.0f, y, 5.0f), Vec3(1000.0f, y, 5.0f), Vec3(1000.0f, y, -60.0f),
            Vec3(-1000.0f, y, -60.0f));
  }
  const FrameGeometry g = GeometryOf(scene, kW, kH);
  const raster::TileGrid grid(kW, kH, 32);
  const std::vector<std::vector<BinnedSetup>> want = ReferenceBins(g, grid);

  raster::BinnedFrame frame;
  raster::binTriangles(g, grid, frame);
  size_t setups = 0, kept_apart = 0;
  for (const raster::ChunkBins& c : frame.chunks) {
    setups += c.setup_count;
    if (!c.own_setups.empty()) kept_apart += c.setup_count;
  }
  EXPECT_EQ(frame.stats.triangles_clipped, g.primitiveCount());
  EXPECT_GT(setups, g.primitiveCount());  // the fans outnumber the triangles
  EXPECT_GT(kept_apart, 0u);              // so some chunk found the store full
  ExpectSameBins(want, TileLists(frame), "first frame");

  const large::Counters before = large::counters();
  raster::binTriangles(g, grid, frame);
  EXPECT_EQ(large::counters().bytes, before.bytes);  // the room was made for it
  for (const raster::ChunkBins& c : frame.chunks) EXPECT_TRUE(c.own_setups.empty());
  ExpectSameBins(want, TileLists(frame), "second frame");
}

TEST(RasterBinning, FastRoundingEqualsLlround) {
  std::vector<double> values = {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5,
                                0.49999999999999994, -0.49999999999999994,
                                4503599627370495.5, -4503599627370495.5, 4503599627370497.0,
                                double(1 << 23) + 0.5, -double(1 << 23) - 0.5};
  std::mt19937_64 rng(3u);
  std::uniform_real_distribution<double> u(-double(1 << 24), double(1 << 24));
  for (int i = 0; i < 200000; ++i) values.push_back(u(rng));
  for (int i = -4000; i <= 4000; ++i) values.push_back(double(i) / 8.0);  // halves, exactly
  for (double d : values) ASSERT_EQ(raster::roundHalfAway(d), std::llround(d)) << d;
}

// A renderer keeps one FrameGeometry from frame to frame; building into one
// that held another scene (bigger, with vertex colours and tangents) must
// give exactly what a fresh build gives, stale optional arrays emptied.
TEST(FrameGeometryReuse, BuildingIntoAUsedGeometryEqualsAFreshBuild) {
  Scene coloured = RandomScene(9000, 12u);
  for (Mesh& m : coloured.meshes) {
    m.colors.assign(m.positions.size(), Vec4(0.5f, 0.25f, 1.0f, 1.0f));
    m.tangents.assign(m.positions.size(), Vec4(1.0f, 0.0f, 0.0f, -1.0f));
    m.texcoords.assign(m.positions.size(), Vec2(0.25f, 0.75f));
  }
  coloured.materials[1].alpha_mode = AlphaMode::Mask;  // texcoords and has_masked
  const Scene plain = RandomScene(700, 13u);
  const FrameCamera cam_c = makeFrameCamera(*coloured.camera, 200, 150);
  const FrameCamera cam_p = makeFrameCamera(*plain.camera, 90, 70);
  FrameGeometry reused;
  const struct {
    const Scene* scene;
    const FrameCamera* camera;
  } frames[] = {{&coloured, &cam_c}, {&plain, &cam_p}, {&coloured, &cam_c}, {&plain, &cam_p}};
  for (const auto& f : frames) {
    reused.vertex_colour_front.assign(7, Vec3(1.0f));  // as a Gouraud frame leaves them
    reused.vertex_colour_back.assign(7, Vec3(1.0f));
    ASSERT_TRUE(bool(buildFrameGeometry(*f.scene, *f.camera, reused)));
    Expected<FrameGeometry> fresh = buildFrameGeometry(*f.scene, *f.camera);
    ASSERT_TRUE(bool(fresh));
    EXPECT_EQ(reused.clip, fresh->clip);
    EXPECT_EQ(reused.world_position, fresh->world_position);
    EXPECT_EQ(reused.world_normal, fresh->world_normal);
    EXPECT_EQ(reused.vertex_material, fresh->vertex_material);
    EXPECT_EQ(reused.texcoord0, fresh->texcoord0);
    EXPECT_EQ(reused.texcoord1, fresh->texcoord1);
    EXPECT_EQ(reused.color, fresh->color);
    EXPECT_EQ(reused.world_tangent, fresh->world_tangent);
    EXPECT_EQ(reused.vertices, fresh->vertices);
    EXPECT_EQ(reused.material, fresh->material);
    EXPECT_EQ(reused.materials.size(), fresh->materials.size());
    ASSERT_EQ(reused.material_textures.size(), fresh->material_textures.size());
    for (size_t m = 0; m < reused.material_textures.size(); ++m) {
      EXPECT_EQ(reused.material_textures[m].masked, fresh->material_textures[m].masked);
      EXPECT_EQ(reused.material_textures[m].textured, fresh->material_textures[m].textured);
    }
    EXPECT_EQ(reused.has_masked, fresh->has_masked);
    EXPECT_TRUE(reused.vertex_colour_front.empty() && reused.vertex_colour_back.empty());
    EXPECT_EQ(reused.world_to_clip, fresh->world_to_clip);
  }
  EXPECT_TRUE(reused.color.empty());  // the plain scene came last
  EXPECT_TRUE(reused.texcoord0.empty());
  EXPECT_FALSE(reused.has_masked);
}

// The SIMD resolve kernel (gbuffer/resolve_kernel.h) against the scalar
// resolve, bit for bit, on every plane: random triangles from sub-pixel to
// a third of the image (groups of one primitive and of several), back faces
// of a two-sided material, clipped ones, a mesh with vertex colours (left
// to the scalar path), tile sizes whose segments end in partial vectors.
TEST(ResolveKernel, WritesTheScalarResolvesBits) {
  if (!raster::resolveKernelAvailable() || !raster::rasterIsaAvailable(raster::RasterIsa::Avx512))
    GTEST_SKIP() << "no AVX-512 resolve kernel in this build or on this CPU";
  Scene scene = RandomScene(6000, 31u);
  // Mesh 0 coloured (scalar path); mesh 1, double-sided, through the kernel
  // with its back faces.
  scene.meshes[0].colors.assign(scene.meshes[0].positions.size(), Vec4(0.9f, 0.5f, 0.25f, 1.0f));
  constexpr int kW = 203, kH = 151;
  const FrameCamera camera = makeFrameCamera(*scene.camera, kW, kH);
  Expected<FrameGeometry> g = buildFrameGeometry(scene, camera);
  ASSERT_TRUE(bool(g));
  for (int tile : {16, 24, 64, 100}) {
    RasterSettings simd, scalar;
    simd.tile_size = scalar.tile_size = tile;
    simd.isa = raster::RasterIsa::Avx512;
    scalar.isa = raster::RasterIsa::Scalar;
    // The kernel's coefficient planes too, which the table's frames do without.
    simd.per_pixel_coefficients = scalar.per_pixel_coefficients = true;
    GBuffer a, b;
    const GBufferPassStats sa = renderGBuffer(*g, camera, simd, a);
    renderGBuffer(*g, camera, scalar, b);
    EXPECT_GT(sa.bins.triangles_drawn, 2000u);
    size_t back_faces = 0;
    for (size_t p = 0; p < a.pixelCount(); ++p)
      back_faces += isCovered(a.visibility[p]) && isBackFace(a.visibility[p]);
    EXPECT_GT(back_faces, 1000u);
    const std::string what = "tile " + std::to_string(tile);
    EXPECT_TRUE(SameBits(a.visibility, b.visibility)) << what;
    EXPECT_TRUE(SameBits(a.view_depth, b.view_depth)) << what;
    EXPECT_TRUE(SameBits(a.material, b.material)) << what;
    ASSERT_TRUE(a.hasPerPixelCoefficients() && b.hasPerPixelCoefficients()) << what;
    const Plane<float>* planes_a[] = {&a.position.x, &a.position.y, &a.position.z, &a.normal.x,
                                      &a.normal.y,   &a.normal.z,   &a.ka.x,       &a.ka.y,
                                      &a.ka.z,       &a.kd.x,       &a.kd.y,       &a.kd.z,
                                      &a.ks.x,       &a.ks.y,       &a.ks.z,       &a.ke.x,
                                      &a.ke.y,       &a.ke.z,       &a.shininess};
    const Plane<float>* planes_b[] = {&b.position.x, &b.position.y, &b.position.z, &b.normal.x,
                                      &b.normal.y,   &b.normal.z,   &b.ka.x,       &b.ka.y,
                                      &b.ka.z,       &b.kd.x,       &b.kd.y,       &b.kd.z,
                                      &b.ks.x,       &b.ks.y,       &b.ks.z,       &b.ke.x,
                                      &b.ke.y,       &b.ke.z,       &b.shininess};
    for (size_t k = 0; k < std::size(planes_a); ++k)
      EXPECT_TRUE(SameBits(*planes_a[k], *planes_b[k])) << what << ", plane " << k;
  }
}

}  // namespace
}  // namespace tessera
