// Display images: the tone-mapping operators against their formulas
// (SHADING.md "Output", docs/shading-model.md 7.4), automatic exposure on
// frames of known log-average luminance, and the CLI's --tonemap,
// --exposure auto and --png-bits.
//
// The expected values were worked out by hand from the formulas (exact
// rational arithmetic, rounded to 15 digits); none come from the code under
// test.
#include <sys/wait.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "output/tonemap.h"
#include <tessera/image_output.h>
#include <tessera/output.h>

namespace tessera {
namespace {

namespace fs = std::filesystem;
using glm::dvec3;

struct Case {
  dvec3 in;
  dvec3 out;
};

void expectCases(Tonemap op, const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    const dvec3 got = applyTonemap(op, c.in);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(got[k], c.out[k], 1e-12)
          << tonemapName(op) << " of (" << c.in.x << ", " << c.in.y << ", " << c.in.z
          << "), channel " << k;
    }
  }
}

// Inputs of every table: 0, the neutral operator's start of compression
// 0.76, 1, 10, 1000 (grey), a saturated colour above the start and a colour
// below it.
const dvec3 kZero(0.0), kStart(0.76), kOne(1.0), kTen(10.0), kThousand(1000.0);
const dvec3 kSaturated(4.0, 1.0, 0.25), kBelow(0.5, 0.2, 0.05);

TEST(Tonemap, NoneClampsToTheUnitInterval) {
  expectCases(Tonemap::None, {{kZero, kZero},
                              {kStart, kStart},
                              {kOne, kOne},
                              {kTen, kOne},
                              {kThousand, kOne},
                              {kSaturated, {1.0, 1.0, 0.25}},
                              {kBelow, kBelow}});
}

TEST(Tonemap, NeutralMatchesKhronosPbrNeutralFormula) {
  // Ks = 0.76, Kd = 0.15; above Ks:
  //   pn = 1 - (1 - Ks)^2 / (p + 1 - 2 Ks) = 1 - 0.0576 / (p - 0.52)
  //   g  = 1 / (Kd (p - pn) + 1),  out = c (pn / p) g + pn (1 - g)
  // Grey p: out = pn.  p = 1: 1 - 0.0576/0.48 = 0.88.  p = 10: 1 - 0.0576/9.48.
  // p = 1000: 1 - 0.0576/999.48.
  // (4, 1, 0.25): pn = 1 - 0.0576/3.48 = 0.983448275862069,
  //   g = 1 / (0.15 (4 - pn) + 1) = 0.688478...; red = pn,
  //   green = 0.25 pn g + pn (1 - g), blue = 0.0625 pn g + pn (1 - g).
  expectCases(Tonemap::Neutral,
              {{kZero, kZero},
               {kStart, kStart},
               {kOne, dvec3(0.88)},
               {kTen, dvec3(0.993924050632911)},
               {kThousand, dvec3(0.999942370032417)},
               {kSaturated, {0.983448275862069, 0.475637630593563, 0.348684969276437}},
               {kBelow, kBelow}});
}

TEST(Tonemap, NeutralIsTheIdentityBelowTheStartOfCompression) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> channel(0.0, 0.76);
  for (int i = 0; i < 10000; ++i) {
    const dvec3 c(channel(rng), channel(rng), channel(rng));
    const dvec3 out = applyTonemap(Tonemap::Neutral, c);
    ASSERT_EQ(out.x, c.x) << i;
    ASSERT_EQ(out.y, c.y) << i;
    ASSERT_EQ(out.z, c.z) << i;
  }
  // A colour whose brightest channel is just above Ks is compressed (but
  // barely: the curve meets the identity with slope 1).
  const dvec3 above(0.77, 0.4, 0.1);
  const dvec3 out = applyTonemap(Tonemap::Neutral, above);
  EXPECT_LT(out.x, above.x);
  EXPECT_NEAR(out.x, above.x, 1e-3);
}

TEST(Tonemap, NeutralIsContinuousMonotonicAndBelowWhite) {
  double previous = 0.0;
  for (int i = 1; i <= 100000; ++i) {
    const double v = 1e-6 * double(i) * double(i);  // 1e-6 .. 1e4, dense near 0
    const double out = applyTonemap(Tonemap::Neutral, dvec3(v)).x;
    ASSERT_GE(out, previous) << v;
    ASSERT_LT(out, 1.0) << v;
    previous = out;
  }
  // No jump at the start of compression.
  const double ks = 0.76;
  EXPECT_NEAR(applyTonemap(Tonemap::Neutral, dvec3(std::nextafter(ks, 1.0))).x, ks, 1e-12);
  // Hue: the saturated colour keeps its channel order.
  const dvec3 s = applyTonemap(Tonemap::Neutral, kSaturated);
  EXPECT_GT(s.x, s.y);
  EXPECT_GT(s.y, s.z);
}

TEST(Tonemap, ReinhardIsCOverOnePlusC) {
  // 0.76/1.76, 1/2, 10/11, 1000/1001; (4, 1, 0.25) -> (0.8, 0.5, 0.2).
  expectCases(Tonemap::Reinhard,
              {{kZero, kZero},
               {kStart, dvec3(0.431818181818182)},
               {kOne, dvec3(0.5)},
               {kTen, dvec3(0.909090909090909)},
               {kThousand, dvec3(0.999000999000999)},
               {kSaturated, {0.8, 0.5, 0.2}},
               {kBelow, {1.0 / 3.0, 1.0 / 6.0, 0.05 / 1.05}}});
}

TEST(Tonemap, AcesIsNarkowiczFit) {
  // c (2.51 c + 0.03) / (c (2.43 c + 0.59) + 0.14), clamped:
  //   0.76: 1.47256 / 1.99197... = 0.739256855531816
  //   1: 2.54 / 3.16 = 0.80379746835443;  10: 251.3 / 249.04 > 1 -> 1
  //   4: 40.28 / 41.38 = 0.973417109714838;  0.25: 0.164375 / 0.439375 = 0.374110953058321
  expectCases(Tonemap::Aces,
              {{kZero, kZero},
               {kStart, dvec3(0.739256855531816)},
               {kOne, dvec3(0.80379746835443)},
               {kTen, kOne},
               {kThousand, kOne},
               {kSaturated, {0.973417109714838, 0.80379746835443, 0.374110953058321}},
               {kBelow, {0.616306954436451, 0.29954954954955, 0.0442830699131425}}});
}

TEST(Tonemap, DisplayColorExposesThenMapsAndSanitizes) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  // 2^1 exposure of 0.5 grey is 1: neutral gives 0.88.
  EXPECT_NEAR(displayColor(Tonemap::Neutral, 2.0, 0.5f, 0.5f, 0.5f).x, 0.88, 1e-12);
  EXPECT_NEAR(displayColor(Tonemap::Reinhard, 4.0, 0.25f, 0.0f, 0.0f).x, 0.5, 1e-12);
  for (const Tonemap op : {Tonemap::None, Tonemap::Neutral, Tonemap::Reinhard, Tonemap::Aces}) {
    // Negative and NaN channels count as 0, infinity as white. The per-
    // channel operators keep red and green black; neutral desaturates an
    // infinite peak all the way to white.
    const dvec3 c = displayColor(op, 1.0, -1.0f, kNan, kInf);
    const double others = op == Tonemap::Neutral ? 1.0 : 0.0;
    EXPECT_NEAR(c.x, others, 1e-12) << tonemapName(op);
    EXPECT_NEAR(c.y, others, 1e-12) << tonemapName(op);
    EXPECT_NEAR(c.z, 1.0, 1e-12) << tonemapName(op);
    const dvec3 dark = displayColor(op, 1.0, -1.0f, kNan, -kInf);
    EXPECT_EQ(dark, dvec3(0.0)) << tonemapName(op);
  }
}

TEST(Tonemap, NamesRoundTrip) {
  for (const char* name : {"none", "neutral", "reinhard", "aces"}) {
    const std::optional<Tonemap> op = parseTonemap(name);
    ASSERT_TRUE(op) << name;
    EXPECT_EQ(tonemapName(*op), name);
  }
  EXPECT_FALSE(parseTonemap("filmic"));
  EXPECT_FALSE(parseTonemap(""));
  EXPECT_EQ(DisplaySettings{}.tonemap, Tonemap::Neutral);
  EXPECT_EQ(DisplaySettings{}.bits, 8);
  EXPECT_EQ(DisplaySettings{}.exposure, 0.0f);
}

// ---- automatic exposure ----

RgbaImage greyFrame(int width, int height) {
  RgbaImage image(width, height);  // transparent black
  return image;
}

void setPixel(RgbaImage& image, size_t p, float r, float g, float b, float a) {
  image.r[p] = r;
  image.g[p] = g;
  image.b[p] = b;
  image.a[p] = a;
}

TEST(AutoExposure, MapsLogAverageOfCoveredPixelsToMiddleGrey) {
  // 8 covered pixels: four grey at Y = 0.02, four grey at Y = 0.5, so
  //   L = exp((4 ln 0.0201 + 4 ln 0.5001) / 8) = sqrt(0.0201 * 0.5001)
  //   E = log2(0.18 / L).
  // The other 8 pixels are background (alpha 0) with bright RGB that would
  // change L a lot if it were counted.
  RgbaImage image = greyFrame(4, 4);
  for (size_t p = 0; p < 16; ++p) {
    if (p < 4) {
      setPixel(image, p, 0.02f, 0.02f, 0.02f, 1.0f);
    } else if (p < 8) {
      setPixel(image, p, 0.5f, 0.5f, 0.5f, 1.0f);
    } else {
      setPixel(image, p, 50.0f, 50.0f, 50.0f, 0.0f);
    }
  }
  const double y_low = double(0.02f), y_high = double(0.5f);
  const double expected = std::log2(0.18 / std::sqrt((y_low + 1e-4) * (y_high + 1e-4)));
  EXPECT_NEAR(autoExposure(image), expected, 1e-5);
  EXPECT_NEAR(expected, 0.84425, 1e-4);  // the hand value, so the test itself is checked
}

TEST(AutoExposure, UsesRec709LuminanceWeights) {
  // One covered pixel each of pure red 1, pure green 1, pure blue 1:
  //   L = cbrt((0.2126 + 1e-4)(0.7152 + 1e-4)(0.0722 + 1e-4)).
  RgbaImage image = greyFrame(3, 1);
  setPixel(image, 0, 1.0f, 0.0f, 0.0f, 1.0f);
  setPixel(image, 1, 0.0f, 1.0f, 0.0f, 1.0f);
  setPixel(image, 2, 0.0f, 0.0f, 1.0f, 1.0f);
  const double l = std::cbrt((0.2126 + 1e-4) * (0.7152 + 1e-4) * (0.0722 + 1e-4));
  EXPECT_NEAR(autoExposure(image), std::log2(0.18 / l), 1e-5);
}

TEST(AutoExposure, MiddleGreyNeedsNoExposureAndScalingShiftsIt) {
  // A uniform frame at Y: E = log2(0.18 / (Y + 1e-4)); 0.18 - 1e-4 gives 0.
  RgbaImage image = greyFrame(8, 8);
  for (size_t p = 0; p < 64; ++p) setPixel(image, p, 0.1799f, 0.1799f, 0.1799f, 1.0f);
  EXPECT_NEAR(autoExposure(image), 0.0, 1e-5);
  // Four times brighter: two stops down, to within the delta's effect.
  for (size_t p = 0; p < 64; ++p) setPixel(image, p, 4.0f, 4.0f, 4.0f, 1.0f);
  EXPECT_NEAR(autoExposure(image), std::log2(0.18 / 4.0001), 1e-5);
}

TEST(AutoExposure, EmptyFrameGivesZero) {
  RgbaImage image = greyFrame(4, 4);
  for (size_t p = 0; p < 16; ++p) setPixel(image, p, 3.0f, 3.0f, 3.0f, 0.0f);
  EXPECT_EQ(autoExposure(image), 0.0f);
  EXPECT_EQ(autoExposure(RgbaImage()), 0.0f);
}

// ---- the command line ----

#ifndef TESSERA_CLI_PATH
#define TESSERA_CLI_PATH ""
#endif

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class DisplayCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(TESSERA_CLI_PATH).empty()) GTEST_SKIP() << "the CLI is not built";
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tessera-display-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  int run(const std::string& args, std::string* err = nullptr, std::string* out = nullptr) {
    const fs::path err_file = dir_ / "stderr.txt", out_file = dir_ / "stdout.txt";
    const std::string cmd = std::string("'") + TESSERA_CLI_PATH + "' " + args + " >'" +
                            out_file.string() + "' 2>'" + err_file.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    if (err) *err = readAll(err_file);
    if (out) *out = readAll(out_file);
    fs::remove(err_file);
    fs::remove(out_file);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";

TEST_F(DisplayCli, AutoExposureIsTheLogAverageOfTheExrAndIsReported) {
  std::string err;
  ASSERT_EQ(run(std::string("render ") + kRoom + " -o " + path("a.exr") + " --png " +
                    path("a.png") + " --width 64 --height 36 --threads 2 --exposure auto" +
                    " --stats " + path("s.json"),
                &err),
            0)
      << err;
  // The exposure from the EXR's linear beauty, computed here.
  Imf::InputFile in(path("a.exr").c_str());
  const Imath::Box2i window = in.header().dataWindow();
  const int width = window.max.x - window.min.x + 1;
  const int height = window.max.y - window.min.y + 1;
  std::map<std::string, std::vector<float>> planes;
  Imf::FrameBuffer frame;
  for (const char* name : {"R", "G", "B", "A"}) {
    std::vector<float>& data = planes[name];
    data.resize(size_t(width) * size_t(height));
    frame.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(data.data()),
                                  sizeof(float), sizeof(float) * size_t(width)));
  }
  in.setFrameBuffer(frame);
  in.readPixels(window.min.y, window.max.y);
  double sum = 0.0;
  size_t count = 0;
  for (size_t p = 0; p < planes["A"].size(); ++p) {
    if (planes["A"][p] == 0.0f) continue;
    sum += std::log(0.2126 * planes["R"][p] + 0.7152 * planes["G"][p] +
                    0.0722 * planes["B"][p] + 1e-4);
    ++count;
  }
  ASSERT_GT(count, 0u);
  const double expected = std::log2(0.18 / std::exp(sum / double(count)));

  const nlohmann::json stats = nlohmann::json::parse(readAll(path("s.json")));
  ASSERT_TRUE(stats.contains("display")) << stats.dump();
  EXPECT_NEAR(stats["display"]["exposure"].get<double>(), expected, 1e-4);
  EXPECT_EQ(stats["display"]["exposure_mode"], "auto");
  EXPECT_EQ(stats["display"]["tonemap"], "neutral");
  EXPECT_EQ(stats["display"]["png_bits"], 8);
  // Printed with the progress.
  EXPECT_NE(err.find("exposure auto"), std::string::npos) << err;

  // --quiet prints nothing; a fixed exposure is reported as given.
  ASSERT_EQ(run(std::string("render ") + kRoom + " --quiet -o " + path("b.exr") +
                    " --width 64 --height 36 --exposure 1.5 --tonemap aces --png-bits 16" +
                    " --png " + path("b.png") + " --stats " + path("t.json"),
                &err),
            0)
      << err;
  EXPECT_EQ(err, "");
  const nlohmann::json fixed = nlohmann::json::parse(readAll(path("t.json")));
  EXPECT_EQ(fixed["display"]["exposure"].get<double>(), 1.5);
  EXPECT_EQ(fixed["display"]["exposure_mode"], "fixed");
  EXPECT_EQ(fixed["display"]["tonemap"], "aces");
  EXPECT_EQ(fixed["display"]["png_bits"], 16);
  const std::string png = readAll(path("b.png"));
  ASSERT_GT(png.size(), 26u);
  EXPECT_EQ(static_cast<int>(png[24]), 16);  // IHDR bit depth
}

TEST_F(DisplayCli, BadDisplayOptionsAreUsageErrors) {
  for (const char* bad : {"--tonemap filmic", "--tonemap", "--png-bits 12", "--png-bits 8.0",
                          "--exposure autox", "--exposure"}) {
    std::string err;
    EXPECT_EQ(run(std::string("render ") + kRoom + " -o " + path("o.exr") + " " + bad, &err), 2)
        << bad;
    EXPECT_FALSE(err.empty()) << bad;
    EXPECT_FALSE(fs::exists(path("o.exr"))) << bad;
  }
  std::string help;
  ASSERT_EQ(run("render --help", nullptr, &help), 0);
  for (const char* option : {"--tonemap none|neutral|reinhard|aces", "--png-bits 8|16",
                             "--exposure E|auto"}) {
    EXPECT_NE(help.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace tessera
