// The light-count AOV (lightcount.Y) and its heat map: counts are the tile
// list lengths, conservative against a brute-force count of the lights that
// reach each pixel, and reach the files intact.
#include <algorithm>
#include <filesystem>
#include <random>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>
#include <png.h>

#include <tessera/output.h>
#include <tessera/renderer.h>
#include "lighting_fixtures.h"

namespace fs = std::filesystem;

namespace tessera {
namespace {

Frame renderCounts(CullingMode mode) {
  RenderSettings s;
  s.width = 160;
  s.height = 96;
  s.culling = mode;
  s.light_count = true;
  Expected<Frame> f = render(testing::randomLitScene(4, 200), s);
  EXPECT_TRUE(f.ok());
  return std::move(f).value();
}

TEST(LightCountAov, WithoutCullingEveryCoveredPixelCountsEveryLight) {
  const Frame f = renderCounts(CullingMode::None);
  for (size_t p = 0; p < f.gbuffer.pixelCount(); ++p) {
    const float want = isCovered(f.gbuffer.visibility[p]) ? 202.0f : 0.0f;  // 200 + 2 distant
    ASSERT_EQ(f.light_count[p], want) << p;
  }
}

TEST(LightCountAov, CountsAreAtLeastTheLightsThatReachThePixel) {
  const Scene scene = testing::randomLitScene(4, 200);
  const LightSet lights = prepareLights(scene.lights, scene.ambient, AmbientMode::Seed);
  for (CullingMode mode : {CullingMode::Tiles, CullingMode::Clusters}) {
    const Frame f = renderCounts(mode);
    size_t strictly_fewer = 0;
    for (size_t p = 0; p < f.gbuffer.pixelCount(); ++p) {
      if (!isCovered(f.gbuffer.visibility[p])) continue;
      const Vec3 pos = f.gbuffer.position.get(p);
      // Brute force: every light within its influence radius and, for a spot,
      // inside its outer cone (clear of both boundaries by a rounding margin).
      int reach = 0;
      for (const PreparedLight& l : lights.lights) {
        if (l.type == LightType::Distant) {
          ++reach;
          continue;
        }
        const Vec3 to_pixel = pos - l.position;
        const float d = glm::length(to_pixel);
        if (!(d < l.radius * (1.0f - 1e-4f))) continue;
        if (l.type == LightType::Spot &&
            !(glm::dot(to_pixel / d, l.direction) > l.cos_outer + 1e-4f))
          continue;
        ++reach;
      }
      ASSERT_GE(f.light_count[p], float(reach)) << "pixel " << p;
      strictly_fewer += f.light_count[p] < 202.0f;
    }
    EXPECT_GT(strictly_fewer, 0u) << "culling culled nothing";
  }
}

class LightCountFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tessera-lightcount-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(LightCountFiles, ExrChannelHoldsTheCounts) {
  const Frame f = renderCounts(CullingMode::Tiles);
  const fs::path exr = dir_ / "counts.exr";
  ASSERT_TRUE(writeFrameExr(exr, f.images[0].image, f.gbuffer, {Aov::LightCount}, &f.light_count)
                  .ok());
  Imf::InputFile in(exr.c_str());
  ASSERT_NE(in.header().channels().findChannel("lightcount.Y"), nullptr);
  std::vector<float> back(f.gbuffer.pixelCount());
  Imf::FrameBuffer fb;
  fb.insert("lightcount.Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(back.data()),
                                       sizeof(float), sizeof(float) * size_t(f.gbuffer.width)));
  in.setFrameBuffer(fb);
  in.readPixels(0, f.gbuffer.height - 1);
  for (size_t p = 0; p < back.size(); ++p) ASSERT_EQ(back[p], f.light_count[p]);
}

TEST_F(LightCountFiles, AskingForCountsThatWereNotComputedIsAnError) {
  const Frame f = renderCounts(CullingMode::Tiles);
  const Status s = writeFrameExr(dir_ / "x.exr", f.images[0].image, f.gbuffer, {Aov::LightCount});
  EXPECT_FALSE(s.ok());
  EXPECT_FALSE(fs::exists(dir_ / "x.exr"));
}

TEST_F(LightCountFiles, HeatmapIsBlackOnBackgroundAndRedAtTheMaximum) {
  const Frame f = renderCounts(CullingMode::Clusters);
  const fs::path png = dir_ / "heat.png";
  ASSERT_TRUE(writeHeatmapPng(png, f.gbuffer, f.light_count).ok());
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&image, png.c_str()));
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> rgb(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr));
  float top = 0.0f;
  for (float c : f.light_count) top = std::max(top, c);
  bool saw_top = false;
  for (size_t p = 0; p < f.gbuffer.pixelCount(); ++p) {
    const png_byte* px = &rgb[3 * p];
    if (!isCovered(f.gbuffer.visibility[p])) {
      ASSERT_EQ(px[0] + px[1] + px[2], 0) << p;
    } else if (f.light_count[p] == top) {
      saw_top = true;
      EXPECT_NEAR(px[0], 0.85 * 255, 1.0);  // the ramp's last stop, red
      EXPECT_EQ(px[1], 0);
      EXPECT_EQ(px[2], 0);
    }
  }
  EXPECT_TRUE(saw_top);
}

// HSV hue in degrees of a colour with a dominant channel.
double hue(const Vec3& c) {
  const double r = c.x, g = c.y, b = c.z;
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), d = mx - mn;
  if (d <= 0.0) return -1.0;
  double h;
  if (mx == r) h = 60.0 * std::fmod((g - b) / d + 6.0, 6.0);
  else if (mx == g) h = 60.0 * ((b - r) / d + 2.0);
  else h = 60.0 * ((r - g) / d + 4.0);
  return h >= 359.999 ? 0.0 : h;
}

// The ramp as output.h describes it: dark blue at the bottom through green
// and yellow to red at the top, continuous, its hue only ever turning from
// blue toward red, clamped outside [0, 1]. Was RampRunsFromDarkBlueToRed,
// which restated the stops' constants.
TEST(Heatmap, RampTurnsSteadilyFromDarkBlueThroughGreenAndYellowToRed) {
  const Vec3 bottom = heatmapColour(0.0f), top = heatmapColour(1.0f);
  EXPECT_NEAR(hue(bottom), 240.0, 5.0) << "blue";
  EXPECT_LT(0.2126 * bottom.x + 0.7152 * bottom.y + 0.0722 * bottom.z, 0.15) << "dark";
  EXPECT_NEAR(hue(top), 0.0, 5.0) << "red";
  EXPECT_EQ(heatmapColour(-1.0f), bottom);
  EXPECT_EQ(heatmapColour(2.0f), top);
  bool green = false, yellow = false;
  double previous = hue(bottom);
  Vec3 last = bottom;
  constexpr int kSteps = 10000;
  for (int i = 1; i <= kSteps; ++i) {
    const Vec3 c = heatmapColour(float(i) / kSteps);
    EXPECT_LT(glm::length(c - last), 0.01f) << "jump at t = " << float(i) / kSteps;
    const double h = hue(c);
    EXPECT_LE(h, previous + 1e-3) << "the hue turns back at t = " << float(i) / kSteps;
    green = green || std::abs(h - 120.0) < 10.0;
    yellow = yellow || std::abs(h - 60.0) < 10.0;
    previous = h;
    last = c;
  }
  EXPECT_TRUE(green);
  EXPECT_TRUE(yellow);
}

}  // namespace
}  // namespace tessera
