// One streaming read of exactly the G-buffer planes the lighting pass reads
// (tile bounds: view depth and visibility; shading: visibility, position,
// normal and material, 36 bytes a pixel, or with per-pixel coefficients
// ka, kd, ks, ke and shininess instead of material, 84), the memory bound its
// fixed cost is measured against (issue 13, item 5). Chunks of pixels in
// parallel on the caller's oneTBB arena, each plane's part of a chunk summed
// in order: at most 21 sequential streams at once, which the hardware
// prefetchers follow.
#pragma once

#include <cstdint>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <tessera/gbuffer.h>

namespace tessera::bench {

inline std::vector<const uint32_t*> planesLightingReads(const GBuffer& gb) {
  std::vector<const uint32_t*> planes = {gb.visibility.data(),
                                         reinterpret_cast<const uint32_t*>(gb.view_depth.data())};
  const auto add3 = [&](const Plane3& p) {
    for (const Plane<float>* c : {&p.x, &p.y, &p.z})
      planes.push_back(reinterpret_cast<const uint32_t*>(c->data()));
  };
  add3(gb.position);
  add3(gb.normal);
  if (gb.hasPerPixelCoefficients()) {
    planes.push_back(reinterpret_cast<const uint32_t*>(gb.shininess.data()));
    for (const Plane3* p : {&gb.ka, &gb.kd, &gb.ks, &gb.ke}) add3(*p);
  } else {
    planes.push_back(gb.material.data());
  }
  return planes;
}

// Bytes one streaming read reads.
inline size_t streamingReadBytes(const GBuffer& gb) {
  return gb.pixelCount() * planesLightingReads(gb).size() * sizeof(uint32_t);
}

// A value that depends on every word read, so that no read is optimised away.
inline uint32_t streamingRead(const GBuffer& gb) {
  const std::vector<const uint32_t*> planes = planesLightingReads(gb);
  constexpr size_t kChunk = 16384;  // pixels: 64 KB of each plane
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, gb.pixelCount(), kChunk), uint32_t(0),
      [&](const tbb::blocked_range<size_t>& r, uint32_t acc) {
        for (const uint32_t* plane : planes) {
          uint32_t sum = 0;  // integer sums vectorise without reassociation
          for (size_t i = r.begin(); i < r.end(); ++i) sum += plane[i];
          acc ^= sum;
        }
        return acc;
      },
      [](uint32_t a, uint32_t b) { return a ^ b; });
}

}  // namespace tessera::bench
