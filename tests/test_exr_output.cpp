// The EXR writers' options, read back with OpenEXR's own reader: every
// compression with float and half channels, the windows (whole frame and a
// region), the multi-part and layered layouts against the separate files,
// and the camera attributes against the camera, computed here by hand.

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <Imath/half.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "temp_dir_test.h"
#include <tessera/gltf.h>
#include <tessera/image_output.h>
#include <tessera/output.h>
#include <tessera/renderer.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;

using ExrOutput = TempDirTest;

// A channel as OpenEXR reads it: its type in the file and every pixel of the
// data window converted to float by OpenEXR (exact for half and float).
struct ReadChannel {
  Imf::PixelType type;
  std::vector<float> values;
};

struct ReadPart {
  std::string name;
  Imath::Box2i display, data;
  Imf::Compression compression;
  std::map<std::string, ReadChannel> channels;
};

ReadPart readHeaderAndPixels(const Imf::Header& h, const std::function<void(Imf::FrameBuffer&)>& read) {
  ReadPart part;
  part.name = h.hasName() ? h.name() : "";
  part.display = h.displayWindow();
  part.data = h.dataWindow();
  part.compression = h.compression();
  const int w = part.data.max.x - part.data.min.x + 1, rows = part.data.max.y - part.data.min.y + 1;
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
    ReadChannel& c = part.channels[it.name()];
    c.type = it.channel().type;
    c.values.resize(size_t(w) * size_t(rows));
  }
  Imf::FrameBuffer fb;
  for (auto& [name, c] : part.channels)
    fb.insert(name, Imf::Slice::Make(Imf::FLOAT, c.values.data(), part.data.min, w, rows,
                                     sizeof(float), sizeof(float) * size_t(w)));
  read(fb);
  return part;
}

std::vector<ReadPart> readParts(const fs::path& path) {
  Imf::MultiPartInputFile in(path.c_str());
  std::vector<ReadPart> parts;
  for (int i = 0; i < in.parts(); ++i) {
    Imf::InputPart part(in, i);
    parts.push_back(readHeaderAndPixels(in.header(i), [&](Imf::FrameBuffer& fb) {
      part.setFrameBuffer(fb);
      part.readPixels(in.header(i).dataWindow().min.y, in.header(i).dataWindow().max.y);
    }));
  }
  return parts;
}

ReadPart readSingle(const fs::path& path) {
  Imf::InputFile in(path.c_str());
  return readHeaderAndPixels(in.header(), [&](Imf::FrameBuffer& fb) {
    in.setFrameBuffer(fb);
    in.readPixels(in.header().dataWindow().min.y, in.header().dataWindow().max.y);
  });
}

std::vector<float> noise(size_t n, unsigned seed, float scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = d(rng);
  return v;
}

// The value a half channel holds: IEEE binary16 round to nearest even, done
// here on the bits (not with Imath), for normal halves and zero.
float toHalfExpected(float f) {
  if (f == 0.0f) return f;
  const int e = std::ilogb(f);
  EXPECT_GE(e, -14) << "a value the test does not cover: " << f;
  // 10 fraction bits: the spacing at this exponent is 2^(e - 10).
  const double step = std::ldexp(1.0, e - 10);
  return float(std::nearbyint(double(f) / step) * step);  // default mode: to nearest even
}

Imf::Compression imfOf(ExrCompression c) {
  switch (c) {
    case ExrCompression::None: return Imf::NO_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::Dwaa: return Imf::DWAA_COMPRESSION;
    case ExrCompression::Dwab: return Imf::DWAB_COMPRESSION;
  }
  return Imf::NUM_COMPRESSION_METHODS;
}

const ExrCompression kAll[] = {ExrCompression::None, ExrCompression::Rle, ExrCompression::Zips,
                               ExrCompression::Zip,  ExrCompression::Piz, ExrCompression::Dwaa,
                               ExrCompression::Dwab};

bool lossy(ExrCompression c) { return c == ExrCompression::Dwaa || c == ExrCompression::Dwab; }

TEST(ExrNames, CompressionAndLayoutNamesRoundTrip) {
  const char* names[] = {"none", "rle", "zips", "zip", "piz", "dwaa", "dwab"};
  for (size_t i = 0; i < 7; ++i) {
    ASSERT_EQ(parseExrCompression(names[i]), kAll[i]) << names[i];
    EXPECT_EQ(exrCompressionName(kAll[i]), names[i]);
  }
  EXPECT_FALSE(parseExrCompression("zip2"));
  EXPECT_FALSE(parseExrCompression("ZIP"));
  EXPECT_FALSE(lossy(kDefaultExrCompression));
  for (const char* n : {"files", "parts", "layers"})
    EXPECT_EQ(exrLayoutName(*parseExrLayout(n)), n);
  EXPECT_FALSE(parseExrLayout("part"));
}

// Every compression, float and half, a whole frame and a region: OpenEXR
// reads back the channels with their types, the windows, the compression,
// and the pixels (lossless: float exact, half the rounded value; lossy:
// close).
TEST_F(ExrOutput, EveryCompressionAndHalfReadsBackWithTypesWindowsAndPixels) {
  constexpr int kW = 67, kH = 45;  // not a multiple of any block height
  const size_t n = size_t(kW) * kH;
  // Smooth colour (what DWA is made for) and noisy depth.
  std::vector<float> r(n), g(n), b(n), a(n, 1.0f);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + size_t(x);
      r[i] = 0.25f + 0.5f * float(x) / kW;
      g[i] = 0.1f + 0.3f * float(y) / kH;
      b[i] = 0.5f + 0.25f * std::sin(0.1f * float(x + y));
    }
  const std::vector<float> z = noise(n, 7, 100.0f);
  const PixelRect region{5, 9, 40, 31};
  for (ExrCompression c : kAll) {
    for (bool half : {false, true}) {
      for (bool part : {false, true}) {
        SCOPED_TRACE(std::string(exrCompressionName(c)) + (half ? " half" : " float") +
                     (part ? " region" : " frame"));
        const ExrPixelType colour = half ? ExrPixelType::Half : ExrPixelType::Float;
        const std::vector<ImageChannel> channels = {{"R", r.data(), colour},
                                                    {"G", g.data(), colour},
                                                    {"B", b.data(), colour},
                                                    {"A", a.data(), colour},
                                                    {"Z", z.data(), ExrPixelType::Float}};
        ExrWriteOptions o;
        o.compression = c;
        o.threads = 2;
        const fs::path path = dir_ / "out.exr";
        const Status s = part ? writeExr(path, kW, kH, channels, region, o)
                              : writeExr(path, kW, kH, channels, o);
        ASSERT_TRUE(s.ok()) << s.error().message;
        const ReadPart read = readSingle(path);
        EXPECT_EQ(read.compression, imfOf(c));
        EXPECT_EQ(read.display, Imath::Box2i({0, 0}, {kW - 1, kH - 1}));
        const PixelRect d = part ? region : PixelRect{0, 0, kW, kH};
        EXPECT_EQ(read.data, Imath::Box2i({d.x0, d.y0}, {d.x1 - 1, d.y1 - 1}));
        ASSERT_EQ(read.channels.size(), 5u);
        for (const ImageChannel& ch : channels) {
          const ReadChannel& rc = read.channels.at(ch.name);
          EXPECT_EQ(rc.type, ch.type == ExrPixelType::Half ? Imf::HALF : Imf::FLOAT) << ch.name;
          size_t k = 0;
          for (int y = d.y0; y < d.y1; ++y) {
            for (int x = d.x0; x < d.x1; ++x, ++k) {
              const float v = ch.data[size_t(y) * kW + size_t(x)];
              const float want = ch.type == ExrPixelType::Half ? toHalfExpected(v) : v;
              if (lossy(c) && ch.name != "Z") {
                // DWA keeps smooth colour to a few per cent.
                ASSERT_NEAR(rc.values[k], v, 0.03f) << ch.name << " " << x << "," << y;
              } else {
                ASSERT_EQ(rc.values[k], want) << ch.name << " " << x << "," << y;
              }
            }
          }
        }
      }
    }
  }
}

TEST_F(ExrOutput, BadOptionsAreUsageErrorsAndWriteNothing) {
  std::vector<float> p(4, 1.0f);
  ExrWriteOptions bad_threads;
  bad_threads.threads = -1;
  ExrWriteOptions bad_compression;
  bad_compression.compression = static_cast<ExrCompression>(42);
  const fs::path path = dir_ / "x.exr";
  for (const ExrWriteOptions& o : {bad_threads, bad_compression}) {
    const Status s = writeExr(path, 2, 2, {{"R", p.data()}}, o);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
    EXPECT_EQ(s.error().message.rfind(path.string() + ": ", 0), 0u) << s.error().message;
  }
  const Status uint = writeExr(path, 2, 2, {{"R", p.data(), ExrPixelType::Uint}});
  EXPECT_FALSE(uint.ok());
  const Status twice = writeExrParts(path, 2, 2, {{"a", {{"R", p.data()}}}, {"a", {{"R", p.data()}}}},
                                     PixelRect{0, 0, 2, 2});
  EXPECT_FALSE(twice.ok());
  const Status unnamed = writeExrParts(path, 2, 2, {{"", {{"R", p.data()}}}}, PixelRect{0, 0, 2, 2});
  EXPECT_FALSE(unnamed.ok());
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir_));
}

// A small frame of the default scene with three variants and every AOV.
const Frame& renderedFrame(const std::optional<PixelRect>& region) {
  static std::map<bool, Frame> frames;
  auto it = frames.find(region.has_value());
  if (it != frames.end()) return it->second;
  Expected<LoadedScene> scene = loadGltf(TESSERA_SOURCE_DIR "/assets/default/room.gltf");
  EXPECT_TRUE(scene.ok());
  RenderSettings s;
  s.width = 96;
  s.height = 54;
  s.threads = 2;
  s.variants = {ShadingVariant::Phong, ShadingVariant::Flat, ShadingVariant::Toon};
  s.light_count = true;
  s.region = region;
  Expected<Frame> f = render(scene->scene, s);
  EXPECT_TRUE(f.ok()) << f.error().message;
  return frames.emplace(region.has_value(), std::move(*f)).first->second;
}

const std::vector<Aov> kAovs = {Aov::Depth, Aov::Normal, Aov::Position, Aov::Albedo,
                                Aov::LightCount};

// The multi-part and the layered file hold every variant's beauty and
// every AOV once, with the pixels (bits and types) of the separate files,
// whole frame and region alike.
TEST_F(ExrOutput, PartsAndLayersHoldEveryVariantAndAovOnceAsTheSeparateFiles) {
  for (bool region : {false, true}) {
    for (bool half : {false, true}) {
      SCOPED_TRACE(std::string(region ? "region" : "frame") + (half ? " half" : " float"));
      const std::optional<PixelRect> window =
          region ? std::optional<PixelRect>(PixelRect{10, 7, 70, 40}) : std::nullopt;
      const Frame& f = renderedFrame(window);
      FrameExrOptions o;
      o.half = half;
      o.exr.threads = 2;
      // The separate files: the reference.
      std::map<std::string, ReadPart> separate;
      for (const VariantImage& vi : f.images) {
        const std::string name(variantName(vi.variant));
        const fs::path p = dir_ / (name + ".exr");
        ASSERT_TRUE(writeFrameExr(p, vi.image, f.gbuffer, kAovs, &f.light_count,
                                  region ? std::optional<PixelRect>(f.region) : std::nullopt, o)
                        .ok());
        separate[name] = readSingle(p);
      }
      const ReadPart& first = separate.begin()->second;
      const std::vector<ShadingVariant> variants = {ShadingVariant::Phong, ShadingVariant::Flat,
                                                    ShadingVariant::Toon};
      const std::map<std::string, std::vector<std::string>> aov_channels = {
          {"z", {"Z"}},
          {"normal", {"N.X", "N.Y", "N.Z"}},
          {"position", {"P.X", "P.Y", "P.Z"}},
          {"albedo", {"albedo.B", "albedo.G", "albedo.R"}},
          {"lightcount", {"lightcount.Y"}}};
      auto same = [&](const ReadChannel& got, const ReadChannel& want, const std::string& what) {
        EXPECT_EQ(got.type, want.type) << what;
        ASSERT_EQ(got.values.size(), want.values.size()) << what;
        EXPECT_EQ(std::memcmp(got.values.data(), want.values.data(),
                              got.values.size() * sizeof(float)), 0)
            << what << " differs";
      };

      // parts: a part per variant (R,G,B,A), a part per AOV, nothing else.
      const fs::path parts_path = dir_ / "parts.exr";
      ASSERT_TRUE(writeFrameExrs(parts_path, f, kAovs, ExrLayout::Parts, o).ok());
      const std::vector<ReadPart> parts = readParts(parts_path);
      ASSERT_EQ(parts.size(), 3u + 5u);
      std::map<std::string, const ReadPart*> by_name;
      for (const ReadPart& p : parts) {
        EXPECT_TRUE(by_name.emplace(p.name, &p).second) << p.name << " twice";
        EXPECT_EQ(p.display, first.display);
        EXPECT_EQ(p.data, first.data);
      }
      for (ShadingVariant v : variants) {
        const std::string name(variantName(v));
        ASSERT_TRUE(by_name.count(name)) << name;
        const ReadPart& p = *by_name[name];
        ASSERT_EQ(p.channels.size(), 4u) << name;
        for (const char* c : {"R", "G", "B", "A"})
          same(p.channels.at(c), separate[name].channels.at(c), name + " " + c);
      }
      for (const auto& [aov, names] : aov_channels) {
        ASSERT_TRUE(by_name.count(aov)) << aov;
        const ReadPart& p = *by_name[aov];
        ASSERT_EQ(p.channels.size(), names.size()) << aov;
        for (const std::string& c : names) same(p.channels.at(c), first.channels.at(c), aov + " " + c);
      }

      // layers: one part, <variant>.R,G,B,A and the AOV channels once.
      const fs::path layers_path = dir_ / "layers.exr";
      ASSERT_TRUE(writeFrameExrs(layers_path, f, kAovs, ExrLayout::Layers, o).ok());
      const ReadPart layers = readSingle(layers_path);
      EXPECT_EQ(layers.display, first.display);
      EXPECT_EQ(layers.data, first.data);
      EXPECT_EQ(layers.channels.size(), 3u * 4u + 11u);
      for (ShadingVariant v : variants) {
        const std::string name(variantName(v));
        for (const char* c : {"R", "G", "B", "A"})
          same(layers.channels.at(name + "." + c), separate[name].channels.at(c), name + "." + c);
      }
      for (const auto& [aov, names] : aov_channels)
        for (const std::string& c : names) same(layers.channels.at(c), first.channels.at(c), c);

      // frameExrParts names what was written.
      for (ExrLayout layout : {ExrLayout::Parts, ExrLayout::Layers}) {
        const std::vector<FrameExrPart> want = frameExrParts(variants, kAovs, layout, half);
        Expected<std::vector<ExrPart>> got =
            readExrParts(layout == ExrLayout::Parts ? parts_path : layers_path);
        ASSERT_TRUE(got.ok()) << got.error().message;
        ASSERT_EQ(got->size(), want.size());
        for (size_t i = 0; i < want.size(); ++i) {
          EXPECT_EQ((*got)[i].name, want[i].name);
          std::map<std::string, ExrPixelType> have, expect;
          for (const ExrChannelPixels& c : (*got)[i].image.channels) have[c.name] = c.type;
          for (size_t k = 0; k < want[i].channels.size(); ++k)
            expect[want[i].channels[k]] = want[i].types[k];
          EXPECT_EQ(have, expect) << want[i].name;
        }
      }
    }
  }
}

// --half: colour and normals are half, depth, positions and counts float.
TEST_F(ExrOutput, HalfKeepsDepthPositionsAndCountsFloat) {
  const Frame& f = renderedFrame(std::nullopt);
  FrameExrOptions o;
  o.half = true;
  const fs::path p = dir_ / "half.exr";
  ASSERT_TRUE(writeFrameExr(p, f.images[0].image, f.gbuffer, kAovs, &f.light_count, {}, o).ok());
  const ReadPart read = readSingle(p);
  for (const auto& [name, c] : read.channels) {
    const bool exact = name == "Z" || name.rfind("P.", 0) == 0 || name == "lightcount.Y";
    EXPECT_EQ(c.type, exact ? Imf::FLOAT : Imf::HALF) << name;
  }
  // The half channels hold the rounded float planes.
  const std::vector<float>& nx = read.channels.at("N.X").values;
  for (size_t i = 0; i < nx.size(); ++i) {
    const float v = f.gbuffer.normal.x[i];
    if (std::fabs(v) >= 6.2e-5f || v == 0.0f) {
      ASSERT_EQ(nx[i], toHalfExpected(v)) << i;
    }
  }
}

// The header's camera, as a compositor uses it: world points through
// worldToNDC land where the camera, built here from its eye, target and
// field of view, puts them; worldToCamera is that camera's frame with +z
// toward the target; every covered pixel's world position maps back to
// the pixel's centre.
TEST_F(ExrOutput, HeaderMatricesHoldTheCamera) {
  Expected<LoadedScene> scene = loadGltf(TESSERA_SOURCE_DIR "/assets/default/room.gltf");
  ASSERT_TRUE(scene.ok());
  const int kW = 160, kH = 100;
  const Vec3 eye(1.5f, 2.0f, 6.0f), target(-0.5f, 0.75f, 0.0f);
  const double fov = 50.0 * kPi / 180.0;
  RenderSettings s;
  s.width = kW;
  s.height = kH;
  s.default_camera = true;
  s.look_from = eye;
  s.look_at = target;
  s.fov = float(fov);
  Expected<Frame> f = render(scene->scene, s);
  ASSERT_TRUE(f.ok()) << f.error().message;
  FrameExrOptions o;
  o.exr.attributes = frameExrAttributes(*f, s, "room.gltf");
  const fs::path p = dir_ / "camera.exr";
  ASSERT_TRUE(writeFrameExr(p, f->images[0].image, f->gbuffer, {Aov::Position}, nullptr, {}, o).ok());

  Imf::InputFile in(p.c_str());
  const Imf::Header& h = in.header();
  ASSERT_TRUE(Imf::hasWorldToCamera(h));
  ASSERT_TRUE(Imf::hasWorldToNDC(h));
  const Imath::M44f w2c = Imf::worldToCamera(h);
  const Imath::M44f w2ndc = Imf::worldToNDC(h);

  // The camera by hand: forward to the target, right = forward x world up.
  const glm::dvec3 e(eye), fwd = glm::normalize(glm::dvec3(target) - e);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(0, 1, 0)));
  const glm::dvec3 up = glm::cross(right, fwd);
  const double t = std::tan(fov / 2), aspect = double(kW) / kH;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-3.0, 3.0);
  for (int i = 0; i < 50; ++i) {
    const glm::dvec3 q = glm::dvec3(target) + glm::dvec3(d(rng), d(rng), d(rng));
    const glm::dvec3 rel = q - e;
    const double cx = glm::dot(rel, right), cy = glm::dot(rel, up), cz = glm::dot(rel, fwd);
    ASSERT_GT(cz, 0.5);
    Imath::V3f cam;
    w2c.multVecMatrix(Imath::V3f(float(q.x), float(q.y), float(q.z)), cam);
    EXPECT_NEAR(cam.x, cx, 1e-4) << i;
    EXPECT_NEAR(cam.y, cy, 1e-4) << i;
    EXPECT_NEAR(cam.z, cz, 1e-4) << i;  // left-handed: +z is the viewing direction
    Imath::V3f ndc;
    w2ndc.multVecMatrix(Imath::V3f(float(q.x), float(q.y), float(q.z)), ndc);  // divides by w
    EXPECT_NEAR(ndc.x, 0.5 + 0.5 * cx / (cz * t * aspect), 1e-5) << i;
    EXPECT_NEAR(ndc.y, 0.5 - 0.5 * cy / (cz * t), 1e-5) << i;
  }
  // The screen window: the image plane at distance 1, centred.
  EXPECT_NEAR(h.screenWindowWidth(), 2 * t * aspect, 1e-5);
  EXPECT_EQ(h.screenWindowCenter(), Imath::V2f(0, 0));
  EXPECT_NEAR(h.pixelAspectRatio(), 1.0f, 1e-6);

  // Rendered points: each covered pixel's position projects to its centre.
  std::vector<float> px(size_t(kW) * kH), py(px.size()), pz(px.size());
  Imf::FrameBuffer fb;
  fb.insert("P.X", Imf::Slice(Imf::FLOAT, (char*)px.data(), 4, 4 * kW));
  fb.insert("P.Y", Imf::Slice(Imf::FLOAT, (char*)py.data(), 4, 4 * kW));
  fb.insert("P.Z", Imf::Slice(Imf::FLOAT, (char*)pz.data(), 4, 4 * kW));
  in.setFrameBuffer(fb);
  in.readPixels(0, kH - 1);
  int covered = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const size_t i = size_t(y) * kW + size_t(x);
      if (f->images[0].image.a[i] == 0.0f) continue;
      ++covered;
      Imath::V3f ndc;
      w2ndc.multVecMatrix(Imath::V3f(px[i], py[i], pz[i]), ndc);
      ASSERT_NEAR(ndc.x * kW, x + 0.5, 0.02) << x << "," << y;
      ASSERT_NEAR(ndc.y * kH, y + 0.5, 0.02) << x << "," << y;
    }
  EXPECT_GT(covered, kW * kH / 2);

  // The strings.
  auto text = [&](const char* name) {
    const auto* a = h.findTypedAttribute<Imf::StringAttribute>(name);
    return a ? a->value() : std::string("(none)");
  };
  EXPECT_EQ(text("tessera/version"), "tessera " TESSERA_VERSION_FOR_TESTS);
  EXPECT_EQ(text("tessera/scene"), "room.gltf");
  const std::string settings = text("tessera/settings");
  EXPECT_NE(settings.find("size=160x100"), std::string::npos) << settings;
  EXPECT_NE(settings.find("fov=50"), std::string::npos) << settings;
  EXPECT_NE(settings.find("shading=phong"), std::string::npos) << settings;
  // And our reader gives them back as written.
  Expected<ExrImage> back = readExr(p);
  ASSERT_TRUE(back.ok());
  ASSERT_TRUE(back->attributes.camera);
  EXPECT_EQ(*back->attributes.camera, *o.exr.attributes.camera);
}

// An orthographic camera: NDC is affine, the screen window in world units.
TEST(ExrCameraAttributes, OrthographicScreenWindowIsInWorldUnits) {
  Camera cam;
  cam.projection = ProjectionType::Orthographic;
  cam.xmag = 4.0f;
  cam.ymag = 2.0f;
  cam.znear = 0.1f;
  cam.zfar = 100.0f;
  const FrameCamera fc = makeFrameCamera(cam, 200, 100);
  const ExrCamera c = exrCamera(fc);
  EXPECT_NEAR(c.screen_window_width, 2.0 * fc.half_width, 1e-6);
  // A point on the axis at any depth is the image centre.
  for (float depth : {1.0f, 10.0f}) {
    const glm::vec4 p = c.world_to_ndc * glm::vec4(fc.eye + depth * fc.forward, 1.0f);
    EXPECT_NEAR(p.x / p.w, 0.5, 1e-6);
    EXPECT_NEAR(p.y / p.w, 0.5, 1e-6);
  }
  const glm::vec4 corner = c.world_to_ndc *
      glm::vec4(fc.eye + 5.0f * fc.forward - float(fc.half_width) * fc.right +
                    float(fc.half_height) * fc.up, 1.0f);
  EXPECT_NEAR(corner.x / corner.w, 0.0, 1e-5);  // left edge
  EXPECT_NEAR(corner.y / corner.w, 0.0, 1e-5);  // top edge
}

}  // namespace
}  // namespace tessera
