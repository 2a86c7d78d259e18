#include <tessera/shading.h>

namespace tessera {

std::string_view variantName(ShadingVariant v) {
  switch (v) {
    case ShadingVariant::Phong: return "phong";
    case ShadingVariant::Gouraud: return "gouraud";
    case ShadingVariant::Flat: return "flat";
    case ShadingVariant::Toon: return "toon";
  }
  return "?";
}

std::optional<ShadingVariant> parseVariant(std::string_view name) {
  for (ShadingVariant v : {ShadingVariant::Phong, ShadingVariant::Gouraud, ShadingVariant::Flat,
                           ShadingVariant::Toon}) {
    if (variantName(v) == name) return v;
  }
  return std::nullopt;
}

}  // namespace tessera
