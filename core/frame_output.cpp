#include "core/frame_output.h"

#include "core/image_output.h"

namespace tessera {

std::optional<Aov> parseAov(std::string_view name) {
  if (name == "z") return Aov::Depth;
  if (name == "normal") return Aov::Normal;
  if (name == "position") return Aov::Position;
  if (name == "albedo") return Aov::Albedo;
  return std::nullopt;
}

Status writeFrameExr(const std::filesystem::path& path, const RgbaImage& beauty,
                     const GBuffer& gb, const std::vector<Aov>& aovs) {
  std::vector<ImageChannel> channels = {
      {"R", beauty.r.data()}, {"G", beauty.g.data()}, {"B", beauty.b.data()},
      {"A", beauty.a.data()}};
  for (Aov aov : aovs) {
    switch (aov) {
      case Aov::Depth:
        channels.push_back({"Z", gb.view_depth.data()});
        break;
      case Aov::Normal:
        channels.push_back({"N.X", gb.normal.x.data()});
        channels.push_back({"N.Y", gb.normal.y.data()});
        channels.push_back({"N.Z", gb.normal.z.data()});
        break;
      case Aov::Position:
        channels.push_back({"P.X", gb.position.x.data()});
        channels.push_back({"P.Y", gb.position.y.data()});
        channels.push_back({"P.Z", gb.position.z.data()});
        break;
      case Aov::Albedo:
        channels.push_back({"albedo.R", gb.kd.x.data()});
        channels.push_back({"albedo.G", gb.kd.y.data()});
        channels.push_back({"albedo.B", gb.kd.z.data()});
        break;
    }
  }
  return writeExr(path, beauty.width, beauty.height, channels);
}

Status writeFramePng(const std::filesystem::path& path, const RgbaImage& beauty,
                     float exposure) {
  return writePng(path, beauty.width, beauty.height, beauty.r.data(), beauty.g.data(),
                  beauty.b.data(), exposure);
}

}  // namespace tessera
