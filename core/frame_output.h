// A rendered frame to files: the EXR (beauty R,G,B,A plus the AOVs asked
// for) and the PNG display image.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "gbuffer/gbuffer.h"

namespace tessera {

// EXR channel groups besides the beauty:
//   Depth    Z                 view-space depth (-z_view), +inf on background
//   Normal   N.X N.Y N.Z       world-space shading normal
//   Position P.X P.Y P.Z       world-space position
//   Albedo   albedo.R/G/B      kd
enum class Aov { Depth, Normal, Position, Albedo };

std::optional<Aov> parseAov(std::string_view name);  // z, normal, position, albedo

Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gbuffer, const std::vector<Aov>& aovs);

Status writeFramePng(const std::filesystem::path& path, const RgbaImage& beauty,
                     float exposure);

}  // namespace tessera
