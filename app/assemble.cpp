#include "app/assemble.h"

#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <tessera/image_output.h>

namespace tessera::cli {
namespace {

std::string rectText(const PixelRect& r) {
  return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
         std::to_string(r.y1);
}

const char* typeName(ExrPixelType t) {
  switch (t) {
    case ExrPixelType::Uint: return "uint";
    case ExrPixelType::Half: return "half";
    case ExrPixelType::Float: break;
  }
  return "float";
}

std::string channelText(const ExrImage& image) {
  std::string s;
  for (const ExrChannelPixels& c : image.channels)
  {
    if (!s.empty()) s += ',';
    s += c.name;
    s += ':';
    s += typeName(c.type);
  }
  return s;
}

size_t pixelSize(ExrPixelType t) { return t == ExrPixelType::Half ? 2 : 4; }

}  // namespace

Status assembleExrs(const AssembleOptions& options) {
  auto usage = [](const std::string& m) { return makeError(ErrorKind::Usage, m); };
  std::vector<ExrImage> parts;
  parts.reserve(options.parts.size());
  for (const std::filesystem::path& p : options.parts) {
    Expected<ExrImage> image = readExr(p);
    if (!image) {
      // --exr-layout parts: say how to make parts that assemble.
      Error e = image.error();
      if (e.message.find("multi-part") != std::string::npos)
        e.message += "; assemble joins single-part EXRs: render the regions with --exr-layout "
                     "files or layers";
      return e;
    }
    parts.push_back(std::move(*image));
  }

  const ExrImage& first = parts.front();
  const std::string& first_name = options.parts.front().string();
  const PixelRect display = first.display_window;
  int64_t covered = 0;
  for (size_t i = 0; i < parts.size(); ++i) {
    const ExrImage& part = parts[i];
    const std::string name = options.parts[i].string();
    if (!(part.display_window == display))
      return usage(name + ": display window " + rectText(part.display_window) + " differs from " +
                   first_name + "'s " + rectText(display));
    if (channelText(part) != channelText(first))
      return usage(name + ": channels " + channelText(part) + " differ from " + first_name +
                   "'s " + channelText(first));
    const PixelRect& d = part.data_window;
    if (d.x0 < display.x0 || d.y0 < display.y0 || d.x1 > display.x1 || d.y1 > display.y1)
      return usage(name + ": data window " + rectText(d) + " reaches outside the display window " +
                   rectText(display));
    for (size_t j = 0; j < i; ++j) {
      if (d.intersects(parts[j].data_window))
        return usage(name + " and " + options.parts[j].string() + " overlap: data windows " +
                     rectText(d) + " and " + rectText(parts[j].data_window));
    }
    covered += int64_t(d.width()) * d.height();
  }
  const int64_t area = int64_t(display.width()) * display.height();
  if (covered != area) {
    // A gap's top-left pixel lies at the right or bottom edge of a part (or
    // the display window's own edge): find one to name.
    std::set<int> xs{display.x0}, ys{display.y0};
    for (const ExrImage& p : parts) {
      if (p.data_window.x1 < display.x1) xs.insert(p.data_window.x1);
      if (p.data_window.y1 < display.y1) ys.insert(p.data_window.y1);
    }
    std::string where;
    if (parts.size() <= 512) {
      for (int y : ys) {
        for (int x : xs) {
          bool inside = false;
          for (const ExrImage& p : parts) inside = inside || p.data_window.contains(x, y);
          if (!inside && where.empty()) where = " (pixel " + std::to_string(x) + "," +
                                                std::to_string(y) + " is in none)";
        }
      }
    }
    return usage(options.output.string() + ": the parts cover " + std::to_string(covered) +
                 " of the display window's " + std::to_string(area) + " pixels" + where);
  }

  // The parts' compression and header attributes (camera, scene, settings):
  // a region's are the whole frame's, so the result is the full render's file.
  ExrImage full;
  full.display_window = display;
  full.data_window = display;
  full.compression = first.compression;
  full.attributes = first.attributes;
  const size_t width = size_t(display.width());
  for (size_t c = 0; c < first.channels.size(); ++c) {
    ExrChannelPixels channel;
    channel.name = first.channels[c].name;
    channel.type = first.channels[c].type;
    const size_t size = pixelSize(channel.type);
    channel.bytes.resize(size * size_t(area));
    for (const ExrImage& part : parts) {
      const PixelRect& d = part.data_window;
      const size_t row = size * size_t(d.width());
      const unsigned char* src = part.channels[c].bytes.data();
      for (int y = d.y0; y < d.y1; ++y) {
        const size_t dst = (size_t(y - display.y0) * width + size_t(d.x0 - display.x0)) * size;
        std::memcpy(channel.bytes.data() + dst, src + size_t(y - d.y0) * row, row);
      }
    }
    full.channels.push_back(std::move(channel));
  }
  return writeExrImage(options.output, full);
}

}  // namespace tessera::cli
