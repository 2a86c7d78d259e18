// The memory budget: what a frame will allocate, checked before it is
// allocated, so a scene or a setting that asks for too much ends in a clear
// ErrorKind::Resource error (exit code 5) instead of the OOM killer.
//
// The budget is a number of bytes; 0 means the default, half the memory this
// process may use (physical memory, or the cgroup limit when lower). The
// estimate counts the large allocations only -- per pixel, per instanced
// vertex, per triangle and per light -- each rounded up (see the constants).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <tessera/error.h>
#include <tessera/scene.h>

#include "core/memory_budget.h"

namespace tessera {

struct RenderSettings;

// The frame's big allocations, in bytes.
struct FrameFootprint {
  uint64_t pixels = 0;     // G-buffer planes plus one RGBA float image per variant
  uint64_t geometry = 0;   // instanced vertices and triangles (vertex stage, setup, bins)
  uint64_t lights = 0;
  uint64_t total() const { return pixels + geometry + lights; }
};

struct FrameSize {
  int width = 0, height = 0;
  uint64_t instanced_vertices = 0;
  uint64_t triangles = 0;
  uint64_t lights = 0;
  size_t variants = 1;
  bool gouraud = false;  // adds a G-buffer plane and per-vertex colours
  // The G-buffer's per-pixel coefficient planes: textures, vertex colours
  // or RenderSettings::per_pixel_coefficients.
  bool per_pixel_coefficients = false;
};

FrameFootprint estimateFrame(const FrameSize& size);

// ErrorKind::Resource when estimateFrame(size).total() > budget_bytes (0:
// the default budget): "<what>: the frame needs about N MiB (...), over the
// memory budget of M MiB". `what` names the scene file where there is one.
Status checkFrameBudget(const FrameSize& size, uint64_t budget_bytes, const std::string& what);

// The same for a scene and the settings it will be rendered with (the budget
// is settings.memory_budget), resolving the image size as the renderer does
// (an invalid size is left to the renderer).
Status checkFrameBudget(const Scene& scene, const RenderSettings& settings,
                        const std::string& what);

}  // namespace tessera
