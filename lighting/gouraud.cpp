#include "lighting/gouraud.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "gbuffer/surface_coefficients.h"
#include "lighting/shade_point.h"

namespace tessera {

void shadeVertices(FrameGeometry& g, const FrameCamera& camera, const LightSet& lights,
                   const ShadingSettings& settings) {
  const size_t n = g.vertexCount();
  g.vertex_colour_front.assign(n, Vec3(0.0f));
  g.vertex_colour_back.assign(n, Vec3(0.0f));
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const Material& m = g.materials[g.vertex_material[v]];
      const SurfaceCoefficients c = coefficientsAtVertex(g, v);
      SurfacePoint sp;
      sp.position = g.world_position[v];
      sp.normal = g.world_normal[v];
      sp.view = camera.viewDirection(sp.position);
      sp.ka = c.ka;
      sp.kd = c.kd;
      sp.ks = c.ks;
      sp.ke = c.ke;
      sp.shininess = c.shininess;
      g.vertex_colour_front[v] = shadePoint(sp, lights, settings);
      if (m.double_sided) {
        sp.normal = -sp.normal;
        g.vertex_colour_back[v] = shadePoint(sp, lights, settings);
      }
    }
  });
}

}  // namespace tessera
