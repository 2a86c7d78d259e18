// The toon variant's outlines, a post pass over the G-buffer: a covered
// pixel turns black where, within outline_width pixels, a neighbour is
// background, lies farther by more than depth_threshold (relative), or has a
// normal with dot(n_a, n_b) < normal_threshold. Only the nearer side of a
// jump is drawn, so a line is outline_width pixels wide.
#pragma once

#include <tessera/image.h>
#include <tessera/gbuffer.h>
#include <tessera/shading.h>

namespace tessera {

// Returns the number of outline pixels drawn.
size_t drawToonOutlines(const GBuffer& gbuffer, const ToonSettings& settings, RgbaImage& image);

}  // namespace tessera
