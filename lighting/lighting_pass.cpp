#include "lighting/lighting_pass.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "lighting/shade_point.h"

namespace tessera {
namespace {

// Calls fn(x0, y0, x1, y1) for each lighting tile, in parallel.
template <class Fn>
void forEachLightingTile(int width, int height, Fn fn) {
  const int t = kDefaultLightingTile;
  const int tiles_x = (width + t - 1) / t, tiles_y = (height + t - 1) / t;
  tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
    const int x0 = (tile % tiles_x) * t, y0 = (tile / tiles_x) * t;
    fn(x0, y0, std::min(width, x0 + t), std::min(height, y0 + t));
  });
}

}  // namespace

void shadeGBuffer(const GBuffer& gb, const FrameCamera& camera, const LightSet& lights,
                  const ShadingSettings& settings, bool toon, RgbaImage& out) {
  out = RgbaImage(gb.width, gb.height);
  forEachLightingTile(gb.width, gb.height, [&](int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const size_t p = gb.index(x, y);
        if (!isCovered(gb.visibility[p])) continue;
        SurfacePoint sp;
        sp.position = gb.position.get(p);
        sp.normal = gb.normal.get(p);
        sp.view = camera.viewDirection(sp.position);
        sp.ka = gb.ka.get(p);
        sp.kd = gb.kd.get(p);
        sp.ks = gb.ks.get(p);
        sp.ke = gb.ke.get(p);
        sp.shininess = gb.shininess[p];
        const Vec3 c = toon ? shadePointToon(sp, lights, settings)
                            : shadePoint(sp, lights, settings);
        out.r[p] = c.x;
        out.g[p] = c.y;
        out.b[p] = c.z;
        out.a[p] = 1.0f;
      }
    }
  });
}

void copyGouraud(const GBuffer& gb, RgbaImage& out) {
  out = RgbaImage(gb.width, gb.height);
  tbb::parallel_for(size_t(0), gb.pixelCount(), [&](size_t p) {
    if (!isCovered(gb.visibility[p])) return;
    out.r[p] = gb.gouraud.x[p];
    out.g[p] = gb.gouraud.y[p];
    out.b[p] = gb.gouraud.z[p];
    out.a[p] = 1.0f;
  });
}

}  // namespace tessera
