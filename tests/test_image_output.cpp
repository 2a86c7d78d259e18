// EXR and PNG writers and the all-or-nothing file replacement behind them.

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>
#include <png.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "temp_dir_test.h"
#include "output/atomic_file.h"
#include <tessera/image_output.h>
#include <tessera/output.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();


using ImageOutputExr = TempDirTest;
using ImageOutputPng = TempDirTest;
using ImageOutputAtomic = TempDirTest;
using ImageOutputAtomicDeathTest = TempDirTest;

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// Every name in the folder, dot files (our temporaries) included.
std::vector<std::string> listFolder(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The sRGB encoding spelled out here, independent of linearToSrgb.
int expectedSrgb8(double linear) {
  if (!(linear > 0.0)) linear = 0.0;
  if (linear > 1.0) linear = 1.0;
  const double encoded =
      linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255.0 * encoded));
}

struct Rgb8Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;  // RGB, row 0 first
};

Rgb8Image readPng(const fs::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  Rgb8Image result;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    ADD_FAILURE() << "cannot read " << path << ": " << image.message;
    return result;
  }
  image.format = PNG_FORMAT_RGB;
  result.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, result.pixels.data(), 0, nullptr)) {
    ADD_FAILURE() << "cannot decode " << path << ": " << image.message;
  }
  result.width = static_cast<int>(image.width);
  result.height = static_cast<int>(image.height);
  return result;
}

struct ExrImage {
  Imf::Header header;
  std::map<std::string, std::vector<float>> channels;
};

ExrImage readExr(const fs::path& path) {
  Imf::InputFile in(path.c_str());
  ExrImage result{in.header(), {}};
  const Imath::Box2i window = in.header().dataWindow();
  const int width = window.max.x - window.min.x + 1;
  const int height = window.max.y - window.min.y + 1;
  Imf::FrameBuffer frame;
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it) {
    std::vector<float>& data = result.channels[it.name()];
    data.resize(static_cast<std::size_t>(width) * height);
    char* base = reinterpret_cast<char*>(data.data()) -
                 (window.min.x + static_cast<std::ptrdiff_t>(window.min.y) * width) *
                     static_cast<std::ptrdiff_t>(sizeof(float));
    frame.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * width));
  }
  in.setFrameBuffer(frame);
  in.readPixels(window.min.y, window.max.y);
  return result;
}

// The display transform without tone mapping: exposure, clamp, sRGB.
DisplaySettings clampOnly(float exposure = 0.0f, int bits = 8) {
  DisplaySettings display;
  display.exposure = exposure;
  display.tonemap = Tonemap::None;
  display.bits = bits;
  return display;
}

int expectedSrgb16(double linear) {
  if (!(linear > 0.0)) linear = 0.0;
  if (linear > 1.0) linear = 1.0;
  const double encoded =
      linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  return static_cast<int>(std::lround(65535.0 * encoded));
}

// A PNG read with libpng's low-level API, samples as stored (16-bit samples
// not reduced): RGB, row 0 first.
struct PngSamples {
  int width = 0, height = 0, bit_depth = 0, color_type = -1;
  bool srgb = false;
  std::vector<int> samples;
};

// The libpng part of readPngSamples: no C++ object lives in this frame,
// which libpng's errors longjmp back to.
bool decodePng(std::FILE* file, png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  return true;
}

PngSamples readPngSamples(const fs::path& path) {
  PngSamples out;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) {
    ADD_FAILURE() << "cannot open " << path;
    return out;
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (!decodePng(file.get(), png, info)) {
    png_destroy_read_struct(&png, &info, nullptr);
    ADD_FAILURE() << "libpng failed on " << path;
    return out;
  }
  out.width = static_cast<int>(png_get_image_width(png, info));
  out.height = static_cast<int>(png_get_image_height(png, info));
  out.bit_depth = png_get_bit_depth(png, info);
  out.color_type = png_get_color_type(png, info);
  int intent = 0;
  out.srgb = png_get_sRGB(png, info, &intent) != 0;
  png_bytepp rows = png_get_rows(png, info);
  const int bytes = out.bit_depth / 8;
  for (int y = 0; y < out.height; ++y) {
    for (int i = 0; i < 3 * out.width; ++i) {
      const png_bytep v = rows[y] + static_cast<std::ptrdiff_t>(i) * bytes;
      out.samples.push_back(bytes == 2 ? (v[0] << 8) | v[1] : v[0]);
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

// Noise that neither ZIP nor PNG's deflate can shrink much.
std::vector<float> noise(std::size_t count, unsigned seed) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<float> value(0.0f, 1.0f);
  std::vector<float> values(count);
  for (float& v : values) v = value(generator);
  return values;
}

TEST_F(ImageOutputExr, FloatChannelsRoundTripExactlyWithZipCompression) {
  constexpr int kWidth = 7;
  constexpr int kHeight = 5;
  const std::vector<std::string> names = {"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z"};
  std::map<std::string, std::vector<float>> planes;
  for (std::size_t c = 0; c < names.size(); ++c) {
    std::vector<float>& plane = planes[names[c]];
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        // Values no half float could hold, and distinct per channel and pixel.
        plane.push_back(static_cast<float>(c) + 0.001f * x + 1e-7f * y + 1.0f / 3.0f);
      }
    }
  }
  planes["Z"][3] = kInf;  // background depth
  planes["Z"][kWidth * kHeight - 1] = kInf;
  planes["A"][1] = 1e-40f;  // denormal
  planes["N.Y"][2] = -0.0f;
  std::vector<ImageChannel> channels;
  for (const std::string& name : names) channels.push_back({name, planes[name].data()});

  const fs::path path = dir_ / "frame.exr";
  ExrWriteOptions zip;
  zip.compression = ExrCompression::Zip;
  const Status status = writeExr(path, kWidth, kHeight, channels, zip);
  ASSERT_TRUE(status.ok()) << status.error().message;

  const ExrImage image = readExr(path);
  EXPECT_EQ(image.header.compression(), Imf::ZIP_COMPRESSION);
  EXPECT_EQ(image.header.lineOrder(), Imf::INCREASING_Y);
  EXPECT_EQ(image.header.dataWindow(), Imath::Box2i({0, 0}, {kWidth - 1, kHeight - 1}));
  EXPECT_EQ(image.header.displayWindow(), image.header.dataWindow());
  std::vector<std::string> found;
  const Imf::ChannelList& list = image.header.channels();
  for (auto it = list.begin(); it != list.end(); ++it) {
    found.push_back(it.name());
    EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
  }
  std::vector<std::string> expected = names;
  std::sort(expected.begin(), expected.end());  // EXR keeps channels sorted by name
  EXPECT_EQ(found, expected);
  for (const std::string& name : names) {
    const std::vector<float>& written = planes[name];
    const std::vector<float>& read = image.channels.at(name);
    ASSERT_EQ(read.size(), written.size());
    for (std::size_t i = 0; i < written.size(); ++i) {
      EXPECT_TRUE(sameBits(read[i], written[i]))
          << name << "[" << i << "]: " << read[i] << " vs " << written[i];
    }
  }
  EXPECT_EQ(image.channels.at("Z")[3], kInf);
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"frame.exr"});
}

TEST_F(ImageOutputExr, RowZeroIsTheTopScanline) {
  constexpr int kWidth = 3;
  constexpr int kHeight = 4;
  std::vector<float> rows;
  for (int y = 0; y < kHeight; ++y) rows.insert(rows.end(), kWidth, static_cast<float>(y));
  const fs::path path = dir_ / "rows.exr";
  ASSERT_TRUE(writeExr(path, kWidth, kHeight, {{"Y", rows.data()}}).ok());

  // Read the first scanline of the file alone: the one at the data window's
  // top edge must be the caller's row 0.
  Imf::InputFile in(path.c_str());
  const Imath::Box2i window = in.header().dataWindow();
  EXPECT_EQ(window.min.y, 0);
  std::vector<float> top(kWidth, -1.0f);
  Imf::FrameBuffer frame;
  frame.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(top.data()), sizeof(float), 0));
  in.setFrameBuffer(frame);
  in.readPixels(window.min.y);
  EXPECT_EQ(top, std::vector<float>(kWidth, 0.0f));
  in.readPixels(window.max.y);
  EXPECT_EQ(top, std::vector<float>(kWidth, static_cast<float>(kHeight - 1)));
}

TEST_F(ImageOutputExr, InvalidArgumentsAreUsageErrorsAndTouchNoFile) {
  const fs::path path = dir_ / "out.exr";
  writeBytes(path, "previous frame");
  const std::vector<float> plane(4, 1.0f);
  const struct {
    const char* why;
    int width;
    int height;
    std::vector<ImageChannel> channels;
  } cases[] = {
      {"zero width", 0, 2, {{"R", plane.data()}}},
      {"negative height", 2, -1, {{"R", plane.data()}}},
      {"no channels", 2, 2, {}},
      {"empty name", 2, 2, {{"", plane.data()}}},
      {"null data", 2, 2, {{"R", nullptr}}},
      {"duplicate name", 2, 2, {{"R", plane.data()}, {"G", plane.data()}, {"R", plane.data()}}},
  };
  for (const auto& c : cases) {
    const Status status = writeExr(path, c.width, c.height, c.channels);
    ASSERT_FALSE(status.ok()) << c.why;
    EXPECT_EQ(status.error().kind, ErrorKind::Usage) << c.why;
    EXPECT_NE(status.error().message.find(path.string()), std::string::npos)
        << c.why << ": " << status.error().message;
  }
  EXPECT_EQ(readBytes(path), "previous frame");
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"out.exr"});
}

TEST_F(ImageOutputPng, GradientIsSrgbEncodedEightBitRgb) {
  constexpr int kWidth = 256;
  constexpr int kHeight = 3;
  std::vector<float> r, g, b;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const float t = static_cast<float>(x) / (kWidth - 1);
      r.push_back(t);
      g.push_back(1.0f - t);
      b.push_back(t * t * 0.05f * (y + 1));  // dense near the linear toe
    }
  }
  const fs::path path = dir_ / "gradient.png";
  const Status status =
      writePng(path, kWidth, kHeight, r.data(), g.data(), b.data(), clampOnly());
  ASSERT_TRUE(status.ok()) << status.error().message;

  // IHDR straight from the bytes: bit depth 8, colour type 2 (RGB).
  const std::string bytes = readBytes(path);
  ASSERT_GT(bytes.size(), 26u);
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(static_cast<int>(bytes[24]), 8);
  EXPECT_EQ(static_cast<int>(bytes[25]), 2);

  const Rgb8Image image = readPng(path);
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(image.pixels[3 * i + 0], expectedSrgb8(r[i])) << "pixel " << i;
    ASSERT_EQ(image.pixels[3 * i + 1], expectedSrgb8(g[i])) << "pixel " << i;
    ASSERT_EQ(image.pixels[3 * i + 2], expectedSrgb8(b[i])) << "pixel " << i;
  }
  EXPECT_EQ(image.pixels[0], 0);
  EXPECT_EQ(image.pixels[3 * (kWidth - 1)], 255);
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"gradient.png"});
}

TEST_F(ImageOutputPng, ExposureScalesByPowerOfTwo) {
  constexpr int kWidth = 64;
  std::vector<float> v;
  for (int x = 0; x < kWidth; ++x) v.push_back(0.3f * static_cast<float>(x) / (kWidth - 1));
  for (const float exposure : {-2.0f, -0.5f, 1.0f, 1.5f}) {
    const fs::path path = dir_ / "exposed.png";
    ASSERT_TRUE(
        writePng(path, kWidth, 1, v.data(), v.data(), v.data(), clampOnly(exposure)).ok());
    const Rgb8Image image = readPng(path);
    ASSERT_EQ(image.pixels.size(), 3u * kWidth);
    for (int x = 0; x < kWidth; ++x) {
      const int expected = expectedSrgb8(static_cast<double>(v[x]) * std::exp2(exposure));
      ASSERT_EQ(image.pixels[3 * x], expected) << "exposure " << exposure << ", x " << x;
    }
  }
}

TEST_F(ImageOutputPng, OutOfRangeAndNanClampToBlackOrWhite) {
  const std::vector<float> r = {-1.0f, kNan, kInf, -kInf, 2.0f, 1.0f};
  const std::vector<float> zero(r.size(), 0.0f);
  const fs::path path = dir_ / "clamp.png";
  const std::vector<int> expected = {0, 0, 255, 0, 255, 255};
  ASSERT_TRUE(writePng(path, static_cast<int>(r.size()), 1, r.data(), zero.data(), zero.data(),
                       clampOnly())
                  .ok());
  const Rgb8Image image = readPng(path);
  ASSERT_EQ(image.pixels.size(), 3 * r.size());
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_EQ(image.pixels[3 * i], expected[i]) << i;
  // Every operator takes negatives and NaN to black and infinity to white
  // (a lone infinite red channel: the neutral operator's white, not NaN).
  for (const Tonemap op : {Tonemap::Neutral, Tonemap::Reinhard, Tonemap::Aces}) {
    DisplaySettings display;
    display.tonemap = op;
    const std::vector<float> special = {-1.0f, kNan, kInf, -kInf};
    ASSERT_TRUE(writePng(path, 4, 1, special.data(), zero.data(), zero.data(), display).ok());
    const Rgb8Image mapped = readPng(path);
    ASSERT_EQ(mapped.pixels.size(), 12u);
    for (int i : {0, 1, 3}) {
      EXPECT_EQ(mapped.pixels[3 * i], 0) << tonemapName(op) << " " << i;
    }
    EXPECT_EQ(mapped.pixels[3 * 2], 255) << tonemapName(op);
    if (op == Tonemap::Neutral) {
      // Fully desaturated at infinity: white.
      EXPECT_EQ(mapped.pixels[3 * 2 + 1], 255);
      EXPECT_EQ(mapped.pixels[3 * 2 + 2], 255);
    }
  }
}

// The default display transform is the neutral operator: identity below its
// start of compression (0.76), compressed above.
TEST_F(ImageOutputPng, DefaultIsNeutralToneMapping) {
  // 0.5 and 0.7 are below the start; 0.9 grey maps to its compressed peak
  //   pn = 1 - 0.24^2 / (0.9 + 1 - 1.52) = 1 - 0.0576 / 0.38 = 0.848421...
  // (grey stays grey: g blends pn with pn); 4 grey: 1 - 0.0576 / 3.48.
  const std::vector<float> v = {0.5f, 0.7f, 0.9f, 4.0f};
  const std::vector<double> expected = {0.5, 0.7, 1.0 - 0.0576 / 0.38, 1.0 - 0.0576 / 3.48};
  const fs::path path = dir_ / "neutral.png";
  ASSERT_TRUE(writePng(path, 4, 1, v.data(), v.data(), v.data()).ok());
  const Rgb8Image image = readPng(path);
  ASSERT_EQ(image.pixels.size(), 12u);
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(image.pixels[3 * i + c], expectedSrgb8(expected[i])) << i << " " << c;
    }
  }
  // The same through writeFramePng's default.
  RgbaImage frame(4, 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    frame.r[i] = frame.g[i] = frame.b[i] = v[i];
    frame.a[i] = 1.0f;
  }
  const fs::path framed = dir_ / "frame.png";
  ASSERT_TRUE(writeFramePng(framed, frame).ok());
  EXPECT_EQ(readBytes(framed), readBytes(path));
}

TEST_F(ImageOutputPng, SixteenBitRoundTripsThroughLibpng) {
  constexpr int kWidth = 1024;
  constexpr int kHeight = 2;
  std::vector<float> r, g, b;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const float t = static_cast<float>(x) / (kWidth - 1);
      r.push_back(t);
      g.push_back(t * t * 0.01f);  // the linear toe, where 8 bits band
      b.push_back(y == 0 ? 1.0f - t : 2.0f * t);  // above 1: clamped
    }
  }
  const fs::path path = dir_ / "deep.png";
  ASSERT_TRUE(writePng(path, kWidth, kHeight, r.data(), g.data(), b.data(), clampOnly(0, 16)).ok());
  const std::string bytes = readBytes(path);
  ASSERT_GT(bytes.size(), 26u);
  EXPECT_EQ(static_cast<int>(bytes[24]), 16);  // IHDR bit depth
  EXPECT_EQ(static_cast<int>(bytes[25]), 2);   // RGB

  const PngSamples image = readPngSamples(path);
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  EXPECT_EQ(image.bit_depth, 16);
  EXPECT_EQ(image.color_type, PNG_COLOR_TYPE_RGB);
  EXPECT_TRUE(image.srgb);
  ASSERT_EQ(image.samples.size(), 3u * r.size());
  std::vector<int> distinct_g;
  for (std::size_t i = 0; i < r.size(); ++i) {
    ASSERT_EQ(image.samples[3 * i + 0], expectedSrgb16(r[i])) << "pixel " << i;
    ASSERT_EQ(image.samples[3 * i + 1], expectedSrgb16(g[i])) << "pixel " << i;
    ASSERT_EQ(image.samples[3 * i + 2], expectedSrgb16(b[i])) << "pixel " << i;
    if (i < kWidth) distinct_g.push_back(image.samples[3 * i + 1]);
  }
  EXPECT_EQ(image.samples[3 * (kWidth - 1)], 65535);
  // 16 bits resolve the toe that 8 bits flatten into a few steps.
  std::sort(distinct_g.begin(), distinct_g.end());
  const auto unique16 = std::unique(distinct_g.begin(), distinct_g.end()) - distinct_g.begin();
  std::vector<int> eight;
  for (int x = 0; x < kWidth; ++x) eight.push_back(expectedSrgb8(g[x]));
  std::sort(eight.begin(), eight.end());
  const auto unique8 = std::unique(eight.begin(), eight.end()) - eight.begin();
  EXPECT_GT(unique16, 4 * unique8);

  // The 8-bit file of the same planes holds the same values to 8 bits.
  const fs::path shallow = dir_ / "shallow.png";
  ASSERT_TRUE(writePng(shallow, kWidth, kHeight, r.data(), g.data(), b.data(), clampOnly()).ok());
  const PngSamples eight_bit = readPngSamples(shallow);
  ASSERT_EQ(eight_bit.bit_depth, 8);
  ASSERT_EQ(eight_bit.samples.size(), image.samples.size());
  for (std::size_t i = 0; i < image.samples.size(); ++i) {
    ASSERT_NEAR(eight_bit.samples[i], image.samples[i] / 257.0, 0.5 + 1.0 / 257) << i;
  }
}

TEST_F(ImageOutputPng, InvalidArgumentsAreUsageErrorsAndTouchNoFile) {
  const fs::path path = dir_ / "out.png";
  writeBytes(path, "previous frame");
  const std::vector<float> plane(4, 0.5f);
  const float* p = plane.data();
  const std::vector<std::function<Status()>> writes = {
      [&] { return writePng(path, 0, 2, p, p, p); },
      [&] { return writePng(path, 2, -2, p, p, p); },
      [&] { return writePng(path, 2, 2, p, nullptr, p); },
      [&] { return writePng(path, 2, 2, p, p, p, clampOnly(kNan)); },
      [&] { return writePng(path, 2, 2, p, p, p, clampOnly(kInf)); },
      [&] { return writePng(path, 2, 2, p, p, p, clampOnly(0.0f, 12)); },
      [&] { return writePng(path, 2, 2, p, p, p, clampOnly(0.0f, 0)); },
      [&] {
        DisplaySettings display;
        display.tonemap = static_cast<Tonemap>(17);
        return writePng(path, 2, 2, p, p, p, display);
      },
  };
  for (std::size_t i = 0; i < writes.size(); ++i) {
    const Status status = writes[i]();
    ASSERT_FALSE(status.ok()) << "case " << i;
    EXPECT_EQ(status.error().kind, ErrorKind::Usage) << "case " << i;
  }
  EXPECT_EQ(readBytes(path), "previous frame");
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"out.png"});
}

TEST(ImageOutputSrgb, CurveMatchesKnownPoints) {
  EXPECT_EQ(linearToSrgb(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(linearToSrgb(1.0f), 1.0f);
  EXPECT_NEAR(linearToSrgb(0.5f), 0.735357f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(0.18f), 0.461356f, 1e-6f);
  EXPECT_NEAR(linearToSrgb(0.001f), 0.01292f, 1e-7f);  // linear toe
  // The two pieces meet at 0.0031308 (to the curve's published precision).
  const float knee = 0.0031308f;
  EXPECT_NEAR(linearToSrgb(knee), 0.0404499f, 1e-7f);
  EXPECT_NEAR(linearToSrgb(std::nextafter(knee, 1.0f)), linearToSrgb(knee), 1e-6f);
  EXPECT_NEAR(linearToSrgb(std::nextafter(knee, 0.0f)), linearToSrgb(knee), 1e-6f);
  // Monotonic across the knee and everywhere else on a fine grid.
  float previous = linearToSrgb(0.0f);
  for (int i = 1; i <= 10000; ++i) {
    const float next = linearToSrgb(static_cast<float>(i) / 10000.0f);
    ASSERT_GT(next, previous) << i;
    previous = next;
  }
}

TEST_F(ImageOutputAtomic, MissingFolderIsAnOutputErrorNamingThePath) {
  const fs::path missing = dir_ / "no-such-folder";
  const std::vector<float> plane(4, 0.5f);
  const fs::path exr = missing / "frame.exr";
  const fs::path png = missing / "frame.png";
  const Status statuses[] = {
      writeExr(exr, 2, 2, {{"R", plane.data()}}),
      writePng(png, 2, 2, plane.data(), plane.data(), plane.data()),
  };
  const fs::path targets[] = {exr, png};
  for (int i = 0; i < 2; ++i) {
    ASSERT_FALSE(statuses[i].ok());
    EXPECT_EQ(statuses[i].error().kind, ErrorKind::Output);
    const std::string& message = statuses[i].error().message;
    EXPECT_EQ(message.rfind(targets[i].string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(std::strerror(ENOENT)), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_TRUE(listFolder(dir_).empty());
}

TEST_F(ImageOutputAtomic, ParentThatIsAFileFailsAndStaysByteIdentical) {
  const fs::path file = dir_ / "notes.txt";
  writeBytes(file, "not a folder");
  const std::vector<float> plane(4, 0.5f);
  const fs::path target = file / "frame.exr";
  const Status status = writeExr(target, 2, 2, {{"R", plane.data()}});
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().kind, ErrorKind::Output);
  EXPECT_NE(status.error().message.find(target.string()), std::string::npos);
  EXPECT_NE(status.error().message.find(std::strerror(ENOTDIR)), std::string::npos)
      << status.error().message;
  EXPECT_EQ(readBytes(file), "not a folder");
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"notes.txt"});
}

TEST_F(ImageOutputAtomic, NonRegularTargetIsRefusedAndKept) {
  const std::vector<float> plane(4, 0.5f);
  const fs::path folder = dir_ / "frame.png";
  fs::create_directory(folder);
  const fs::path fifo = dir_ / "pipe.exr";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0666), 0);

  const Status onFolder = writePng(folder, 2, 2, plane.data(), plane.data(), plane.data());
  const Status onFifo = writeExr(fifo, 2, 2, {{"R", plane.data()}});
  ASSERT_FALSE(onFolder.ok());
  ASSERT_FALSE(onFifo.ok());
  EXPECT_EQ(onFolder.error().kind, ErrorKind::Output);
  EXPECT_EQ(onFifo.error().kind, ErrorKind::Output);
  EXPECT_NE(onFolder.error().message.find(folder.string()), std::string::npos);
  EXPECT_TRUE(fs::is_directory(folder));
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(listFolder(dir_), (std::vector<std::string>{"frame.png", "pipe.exr"}));
}

TEST_F(ImageOutputAtomic, ExistingFileIsReplacedOnSuccess) {
  const std::vector<float> plane(6, 0.25f);
  const fs::path exr = dir_ / "frame.exr";
  const fs::path png = dir_ / "frame.png";
  writeBytes(exr, "old exr");
  writeBytes(png, "old png");
  ASSERT_TRUE(writeExr(exr, 3, 2, {{"Z", plane.data()}}).ok());
  ASSERT_TRUE(writePng(png, 3, 2, plane.data(), plane.data(), plane.data()).ok());
  EXPECT_EQ(readExr(exr).channels.at("Z"), plane);
  EXPECT_EQ(readPng(png).pixels, std::vector<unsigned char>(18, expectedSrgb8(0.25)));
  EXPECT_EQ(listFolder(dir_), (std::vector<std::string>{"frame.exr", "frame.png"}));
}

TEST_F(ImageOutputAtomic, UncommittedTempFileIsRemovedAndTargetKept) {
  const fs::path target = dir_ / "data.bin";
  writeBytes(target, "original");
  {
    Expected<AtomicFile> file = AtomicFile::create(target);
    ASSERT_TRUE(file.ok()) << file.error().message;
    EXPECT_EQ(file->tempPath().parent_path(), dir_);
    EXPECT_EQ(file->tempPath().filename().string().rfind(".data.bin.tmp-", 0), 0u);
    ASSERT_GE(std::fputs("half written", file->stream()), 0);
    std::fflush(file->stream());
    EXPECT_EQ(readBytes(file->tempPath()), "half written");
    AtomicFile moved = std::move(*file);  // the moved-from one must not delete it
    EXPECT_TRUE(fs::exists(moved.tempPath()));
    EXPECT_EQ(listFolder(dir_).size(), 2u);
  }
  EXPECT_EQ(readBytes(target), "original");
  EXPECT_EQ(listFolder(dir_), std::vector<std::string>{"data.bin"});
}

TEST_F(ImageOutputAtomic, CommitRenamesIntoPlaceThroughSymlinks) {
  const fs::path real = dir_ / "real.bin";
  const fs::path link = dir_ / "link.bin";
  writeBytes(real, "original");
  fs::create_symlink("real.bin", link);

  Expected<AtomicFile> file = AtomicFile::create(link);
  ASSERT_TRUE(file.ok()) << file.error().message;
  std::fputs("replacement", file->stream());
  const Status status = file->commit();
  ASSERT_TRUE(status.ok()) << status.error().message;
  EXPECT_TRUE(file->tempPath().empty());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(readBytes(real), "replacement");
  EXPECT_EQ(listFolder(dir_), (std::vector<std::string>{"link.bin", "real.bin"}));
}

// Ends a death-test child; TearDown does not run there, so it cleans up.
[[noreturn]] void exitChild(const fs::path& dir, int code, const std::string& why) {
  if (code != 0) std::fprintf(stderr, "%s\n", why.c_str());
  std::error_code ec;
  fs::remove_all(dir, ec);
  std::_Exit(code);
}

// Runs a write in a child process where files may not grow past `limit`
// bytes (writes then fail with EFBIG, like a full disk), and checks there
// that it failed as an Output error naming the target, the existing target
// is byte-identical and no temporary file is left. The child is a fresh
// process ("threadsafe" style), so nothing in it runs another test's threads.
[[noreturn]] void runWithFileSizeLimit(const fs::path& dir, const fs::path& target,
                                       rlim_t limit, const std::function<Status()>& write) {
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit size{};
  ::getrlimit(RLIMIT_FSIZE, &size);
  size.rlim_cur = limit;
  if (::setrlimit(RLIMIT_FSIZE, &size) != 0) exitChild(dir, 3, "cannot set RLIMIT_FSIZE");

  const std::string before = readBytes(target);
  const Status status = write();
  if (status.ok()) exitChild(dir, 1, "the write succeeded");
  const Error& error = status.error();
  if (error.kind != ErrorKind::Output) exitChild(dir, 1, "not an Output error: " + error.message);
  if (error.message.rfind(target.string() + ": ", 0) != 0) {
    exitChild(dir, 1, "message does not start with the path: " + error.message);
  }
  if (error.message.find(std::strerror(EFBIG)) == std::string::npos) {
    exitChild(dir, 1, "message does not give the cause: " + error.message);
  }
  if (readBytes(target) != before) exitChild(dir, 1, "the existing file changed");
  const std::vector<std::string> left = listFolder(dir);
  if (left != std::vector<std::string>{target.filename().string()}) {
    std::string names;
    for (const std::string& name : left) names += " " + name;
    exitChild(dir, 1, "folder holds:" + names);
  }
  exitChild(dir, 0, "");
}

TEST_F(ImageOutputAtomicDeathTest, WriteErrorMidFileKeepsExistingExr) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  constexpr int kSize = 64;
  const std::vector<float> r = noise(kSize * kSize, 1);
  const std::vector<float> g = noise(kSize * kSize, 2);
  const fs::path target = dir_ / "frame.exr";
  writeBytes(target, "previous frame");
  EXPECT_EXIT(runWithFileSizeLimit(dir_, target, 4096,
                                   [&] {
                                     return writeExr(target, kSize, kSize,
                                                     {{"R", r.data()}, {"G", g.data()}});
                                   }),
              ::testing::ExitedWithCode(0), "");
}

TEST_F(ImageOutputAtomicDeathTest, WriteErrorMidFileKeepsExistingPng) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  constexpr int kSize = 64;
  const std::vector<float> r = noise(kSize * kSize, 3);
  const std::vector<float> g = noise(kSize * kSize, 4);
  const std::vector<float> b = noise(kSize * kSize, 5);
  const fs::path target = dir_ / "frame.png";
  writeBytes(target, "previous frame");
  EXPECT_EXIT(runWithFileSizeLimit(
                  dir_, target, 4096,
                  [&] { return writePng(target, kSize, kSize, r.data(), g.data(), b.data()); }),
              ::testing::ExitedWithCode(0), "");
}

// The multi-part writer and half channels (converted first, on threads):
// the same all-or-nothing file.
TEST_F(ImageOutputAtomicDeathTest, WriteErrorMidFileKeepsExistingMultiPartAndHalfExr) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  constexpr int kSize = 64;
  const std::vector<float> r = noise(kSize * kSize, 6);
  const std::vector<float> z = noise(kSize * kSize, 7);
  const fs::path target = dir_ / "frame.exr";
  writeBytes(target, "previous frame");
  ExrWriteOptions none;
  none.compression = ExrCompression::None;  // noise: nothing compresses below the limit
  EXPECT_EXIT(runWithFileSizeLimit(dir_, target, 4096,
                                   [&] {
                                     return writeExrParts(
                                         target, kSize, kSize,
                                         {{"beauty", {{"R", r.data(), ExrPixelType::Half}}},
                                          {"z", {{"Z", z.data()}}}},
                                         PixelRect{0, 0, kSize, kSize}, none);
                                   }),
              ::testing::ExitedWithCode(0), "");
}

// Bytes that fit the stdio buffer reach the disk only in commit(): its
// flush must report the failure (as ENOSPC would be, late) and clean up.
TEST_F(ImageOutputAtomicDeathTest, LateWriteErrorFailsCommit) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const fs::path target = dir_ / "data.bin";
  writeBytes(target, "original");
  EXPECT_EXIT(runWithFileSizeLimit(dir_, target, 0,
                                   [&]() -> Status {
                                     Expected<AtomicFile> file = AtomicFile::create(target);
                                     if (!file) return file.error();
                                     std::fputs("a few buffered bytes", file->stream());
                                     return file->commit();
                                   }),
              ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace tessera
