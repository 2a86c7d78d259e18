#include "output/exr_header.h"

#include <ImfMatrixAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <cstring>

namespace tessera {
namespace {

constexpr const char* kVersionAttribute = "tessera/version";

// glm's column-vector M (p' = M * p) as Imath's row-vector matrix
// (p' = p * R, R = transpose(M)): glm's m[i][j] (column i, row j) is R's
// row i, column j, so the elements copy in place.
Imath::M44f toImath(const Mat4& m) {
  Imath::M44f r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[i][j] = m[i][j];
  return r;
}

Mat4 fromImath(const Imath::M44f& r) {
  Mat4 m(1.0f);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = r[i][j];
  return m;
}

}  // namespace

const char* tesseraVersionString() { return "tessera " TESSERA_VERSION; }

Imf::Compression imfCompression(ExrCompression c) {
  switch (c) {
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::Dwaa: return Imf::DWAA_COMPRESSION;
    case ExrCompression::Dwab: return Imf::DWAB_COMPRESSION;
  }
  return Imf::ZIP_COMPRESSION;
}

std::optional<ExrCompression> exrCompression(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION: return ExrCompression::None;
    case Imf::RLE_COMPRESSION: return ExrCompression::Rle;
    case Imf::ZIPS_COMPRESSION: return ExrCompression::Zips;
    case Imf::ZIP_COMPRESSION: return ExrCompression::Zip;
    case Imf::PIZ_COMPRESSION: return ExrCompression::Piz;
    case Imf::DWAA_COMPRESSION: return ExrCompression::Dwaa;
    case Imf::DWAB_COMPRESSION: return ExrCompression::Dwab;
    default: return std::nullopt;
  }
}

void addExrAttributes(Imf::Header& header, const ExrAttributes& attributes) {
  if (attributes.camera) {
    const ExrCamera& c = *attributes.camera;
    Imf::addWorldToCamera(header, toImath(c.world_to_camera));
    Imf::addWorldToNDC(header, toImath(c.world_to_ndc));
    header.screenWindowCenter() = Imath::V2f(c.screen_window_center.x, c.screen_window_center.y);
    header.screenWindowWidth() = c.screen_window_width;
    header.pixelAspectRatio() = c.pixel_aspect_ratio;
  }
  for (const auto& [name, value] : attributes.strings) {
    if (name == "name" || name == "type" || name.empty()) continue;  // the part's own
    header.insert(name, Imf::StringAttribute(value));
  }
  header.insert(kVersionAttribute, Imf::StringAttribute(tesseraVersionString()));
}

ExrAttributes readExrAttributes(const Imf::Header& header) {
  ExrAttributes a;
  if (Imf::hasWorldToCamera(header) && Imf::hasWorldToNDC(header)) {
    ExrCamera c;
    c.world_to_camera = fromImath(Imf::worldToCamera(header));
    c.world_to_ndc = fromImath(Imf::worldToNDC(header));
    c.screen_window_center = Vec2(header.screenWindowCenter().x, header.screenWindowCenter().y);
    c.screen_window_width = header.screenWindowWidth();
    c.pixel_aspect_ratio = header.pixelAspectRatio();
    a.camera = c;
  }
  for (auto it = header.begin(); it != header.end(); ++it) {
    const std::string name = it.name();
    if (name == "name" || name == "type") continue;
    // By type name: dynamic_cast across the library boundary is not reliable.
    if (std::strcmp(it.attribute().typeName(), Imf::StringAttribute::staticTypeName()) == 0)
      a.strings.emplace_back(name, static_cast<const Imf::StringAttribute&>(it.attribute()).value());
  }
  std::sort(a.strings.begin(), a.strings.end());
  return a;
}

}  // namespace tessera
