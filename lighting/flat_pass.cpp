#include "lighting/flat_pass.h"

#include <atomic>
#include <memory>

#include <tbb/parallel_for.h>

#include "gbuffer/surface_coefficients.h"
#include "lighting/shade_point.h"

namespace tessera {

void shadeFlat(const GBuffer& gb, const FrameGeometry& g, const FrameCamera& camera,
               const LightSet& lights, const ShadingSettings& settings, RgbaImage& out) {
  out.reset(gb.width, gb.height);
  // Slot 2 * prim + side: which (primitive, side) pairs some pixel shows.
  const size_t slots = 2 * g.primitiveCount();
  std::unique_ptr<std::atomic<uint8_t>[]> visible(new std::atomic<uint8_t>[slots]);
  tbb::parallel_for(size_t(0), slots, [&](size_t s) {
    visible[s].store(0, std::memory_order_relaxed);
  });
  const auto slotOf = [](uint32_t vis) {
    return 2 * size_t(primitiveOf(vis)) + (isBackFace(vis) ? 1 : 0);
  };
  tbb::parallel_for(size_t(0), gb.pixelCount(), [&](size_t p) {
    const uint32_t vis = gb.visibility[p];
    if (isCovered(vis)) visible[slotOf(vis)].store(1, std::memory_order_relaxed);
  });

  std::vector<Vec3> colour(slots, Vec3(0.0f));
  tbb::parallel_for(size_t(0), slots, [&](size_t s) {
    if (!visible[s].load(std::memory_order_relaxed)) return;
    const size_t prim = s / 2;
    const uint32_t* idx = &g.vertices[3 * prim];
    const Vec3 p1 = g.world_position[idx[0]], p2 = g.world_position[idx[1]],
               p3 = g.world_position[idx[2]];
    Vec3 n = glm::cross(p2 - p1, p3 - p1);
    const float len = glm::length(n);
    n = len > 0.0f ? n / len : Vec3(0.0f, 0.0f, 1.0f);
    if (s % 2 == 1) n = -n;
    const SurfaceCoefficients c = coefficientsAtCentroid(g, prim);
    SurfacePoint sp;
    sp.position = (p1 + p2 + p3) / 3.0f;
    sp.normal = n;
    sp.view = camera.viewDirection(sp.position);
    sp.ka = c.ka;
    sp.kd = c.kd;
    sp.ks = c.ks;
    sp.ke = c.ke;
    sp.shininess = c.shininess;
    colour[s] = shadePoint(sp, lights, settings);
  });

  tbb::parallel_for(size_t(0), gb.pixelCount(), [&](size_t p) {
    const uint32_t vis = gb.visibility[p];
    if (!isCovered(vis)) return;
    const Vec3 c = colour[slotOf(vis)];
    out.r[p] = c.x;
    out.g[p] = c.y;
    out.b[p] = c.z;
    out.a[p] = 1.0f;
  });
}

}  // namespace tessera
