#include "gbuffer/surface_coefficients.h"

namespace tessera {
namespace {

// The material's coefficients with UV set k at uv[k] and vertex colour
// `colour`.
SurfaceCoefficients at(const FrameGeometry& g, uint32_t material, const Vec2 uv[2], Vec4 colour) {
  const Material& m = g.materials[material];
  const MaterialTextures& t = g.material_textures[material];
  const bool coloured = !g.color.empty();
  if (!t.textured && !coloured) return materialCoefficients(m);
  return mappedCoefficients(m, t, colour, coloured, [&](const TextureSlot& slot) {
    return sampleSlot(slot, uv[slot.texcoord], Vec2(0.0f), Vec2(0.0f));
  });
}

Vec2 texcoord(const std::vector<Vec2>& set, size_t v) {
  return set.empty() ? Vec2(0.0f) : set[v];
}

}  // namespace

SurfaceCoefficients coefficientsAtVertex(const FrameGeometry& g, size_t v) {
  const Vec2 uv[2] = {texcoord(g.texcoord0, v), texcoord(g.texcoord1, v)};
  const Vec4 colour = g.color.empty() ? Vec4(1.0f) : g.color[v];
  return at(g, g.vertex_material[v], uv, colour);
}

SurfaceCoefficients coefficientsAtCentroid(const FrameGeometry& g, size_t p) {
  const uint32_t* idx = &g.vertices[3 * p];
  Vec2 uv[2];
  for (int k = 0; k < 2; ++k) {
    const std::vector<Vec2>& set = k == 0 ? g.texcoord0 : g.texcoord1;
    uv[k] = (texcoord(set, idx[0]) + texcoord(set, idx[1]) + texcoord(set, idx[2])) / 3.0f;
  }
  Vec4 colour(1.0f);
  if (!g.color.empty()) colour = (g.color[idx[0]] + g.color[idx[1]] + g.color[idx[2]]) / 3.0f;
  return at(g, g.material[p], uv, colour);
}

}  // namespace tessera
