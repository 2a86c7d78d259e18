// Regions of a frame (--region) and tessera assemble (issue 14): EXR data
// windows written and read back, the parts of a frame joined into the full
// render's file bit for bit, and parts that do not fit together refused.
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/image_output.h>

#include "test_frames_util.h"

namespace {

using namespace tessera;
using namespace tessera::frames_test;

TEST(ExrDataWindow, APartOfTheFrameIsStoredWithTheFrameAsDisplayWindow) {
  const int w = 9, h = 7;
  std::vector<float> r(w * h), z(w * h);
  for (int i = 0; i < w * h; ++i) {
    r[size_t(i)] = float(i) * 0.25f;
    z[size_t(i)] = -float(i);
  }
  const fs::path dir = fs::temp_directory_path() / ("tessera-dw-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const PixelRect part{2, 1, 7, 5};
  ASSERT_TRUE(writeExr(dir / "p.exr", w, h, {{"R", r.data()}, {"Z", z.data()}}, part));
  Expected<ExrImage> image = readExr(dir / "p.exr");
  ASSERT_TRUE(image) << image.error().message;
  EXPECT_EQ(image->display_window, (PixelRect{0, 0, w, h}));
  EXPECT_EQ(image->data_window, part);
  ASSERT_EQ(image->channels.size(), 2u);
  EXPECT_EQ(image->channels[0].name, "R");  // sorted by name
  EXPECT_EQ(image->channels[1].name, "Z");
  for (int y = part.y0; y < part.y1; ++y) {
    for (int x = part.x0; x < part.x1; ++x) {
      const size_t i = size_t((y - part.y0) * part.width() + (x - part.x0));
      float got_r, got_z;
      std::memcpy(&got_r, image->channels[0].bytes.data() + 4 * i, 4);
      std::memcpy(&got_z, image->channels[1].bytes.data() + 4 * i, 4);
      EXPECT_EQ(got_r, r[size_t(y * w + x)]);
      EXPECT_EQ(got_z, z[size_t(y * w + x)]);
    }
  }
  // Read back and written again: the same file, byte for byte.
  ASSERT_TRUE(writeExrImage(dir / "q.exr", *image));
  EXPECT_EQ(slurp(dir / "q.exr"), slurp(dir / "p.exr"));
  // The whole frame through both writers.
  ASSERT_TRUE(writeExr(dir / "full.exr", w, h, {{"R", r.data()}, {"Z", z.data()}}));
  Expected<ExrImage> full = readExr(dir / "full.exr");
  ASSERT_TRUE(full);
  EXPECT_EQ(full->data_window, (PixelRect{0, 0, w, h}));
  ASSERT_TRUE(writeExrImage(dir / "full2.exr", *full));
  EXPECT_EQ(slurp(dir / "full2.exr"), slurp(dir / "full.exr"));

  for (const PixelRect& bad : {PixelRect{0, 0, 0, 5}, PixelRect{-1, 0, 3, 3},
                               PixelRect{0, 0, w + 1, h}, PixelRect{3, 3, 2, 4}}) {
    const Status s = writeExr(dir / "bad.exr", w, h, {{"R", r.data()}}, bad);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
    EXPECT_FALSE(fs::exists(dir / "bad.exr"));
  }
  fs::remove_all(dir);
}

TEST(ExrRead, MissingTruncatedAndForeignFilesAreInputErrors) {
  const fs::path dir = fs::temp_directory_path() / ("tessera-rd-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<float> r(64 * 64, 0.5f);
  ASSERT_TRUE(writeExr(dir / "a.exr", 64, 64, {{"R", r.data()}}));
  const std::string bytes = slurp(dir / "a.exr");
  {
    std::ofstream(dir / "cut.exr", std::ios::binary) << bytes.substr(0, bytes.size() - 10);
    std::ofstream(dir / "head.exr", std::ios::binary) << bytes.substr(0, 40);
    std::ofstream(dir / "text.exr", std::ios::binary) << "not an image";
  }
  for (const char* name : {"missing.exr", "cut.exr", "head.exr", "text.exr"}) {
    SCOPED_TRACE(name);
    Expected<ExrImage> image = readExr(dir / name);
    ASSERT_FALSE(image);
    EXPECT_EQ(image.error().kind, ErrorKind::Scene);
    EXPECT_NE(image.error().message.find(name), std::string::npos);
  }
  EXPECT_TRUE(readExr(dir / "a.exr"));
  fs::remove_all(dir);
}

class Assemble : public CliFolder {
 protected:
  std::string regionArg(const PixelRect& r) {
    return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
           std::to_string(r.y1);
  }
};

TEST_F(Assemble, RegionPartsJoinIntoTheFullRenderBitForBit) {
  const int w = 97, h = 55;  // odd sizes: no tile or 2x2 split lines up
  const std::string common = "render " + animatedRoom() + " --quiet --width " +
                             std::to_string(w) + " --height " + std::to_string(h) +
                             " --aov z,normal,position,albedo,lightcount --shading phong,toon" +
                             " --tile 16 --frames 3";
  ASSERT_EQ(run(common + " -o " + path("full.exr")).code, 0);
  // Two layouts: an uneven 2x2 grid, and three strips of different heights.
  const std::vector<std::vector<PixelRect>> layouts = {
      {{0, 0, 41, 23}, {41, 0, w, 23}, {0, 23, 41, h}, {41, 23, w, h}},
      {{0, 0, w, 1}, {0, 1, w, 30}, {0, 30, w, h}},
  };
  for (size_t l = 0; l < layouts.size(); ++l) {
    SCOPED_TRACE(l);
    std::vector<std::string> parts[2];  // phong, toon
    for (size_t i = 0; i < layouts[l].size(); ++i) {
      const std::string part = path("part" + std::to_string(l) + "_" + std::to_string(i) + ".exr");
      CliRun r = run(common + " --region " + regionArg(layouts[l][i]) + " -o " + part);
      ASSERT_EQ(r.code, 0) << r.err;
      const std::string stem = part.substr(0, part.size() - 4);
      parts[0].push_back(stem + ".phong.exr");
      parts[1].push_back(stem + ".toon.exr");
      Expected<ExrImage> image = readExr(parts[0].back());
      ASSERT_TRUE(image) << image.error().message;
      EXPECT_EQ(image->data_window, layouts[l][i]);
      EXPECT_EQ(image->display_window, (PixelRect{0, 0, w, h}));
    }
    const char* variants[] = {"phong", "toon"};
    for (int v = 0; v < 2; ++v) {
      SCOPED_TRACE(variants[v]);
      const std::string out = path(std::string("joined.") + variants[v] + ".exr");
      std::string args = "assemble -o " + out;
      // In any order.
      for (auto it = parts[v].rbegin(); it != parts[v].rend(); ++it) args += " " + *it;
      CliRun r = run(args);
      ASSERT_EQ(r.code, 0) << r.err;
      const std::string full = path(std::string("full.") + variants[v] + ".exr");
      EXPECT_TRUE(sameExrPixels(out, full));
      EXPECT_EQ(slurp(out), slurp(full)) << "not the full render's file byte for byte";
    }
  }
  EXPECT_FALSE(anyTemporary());
}

TEST_F(Assemble, OiiotoolPasteOfThePartsGivesTheSamePixels) {
  if (std::system("command -v oiiotool >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "no oiiotool (Debian: openimageio-tools)";
  const int w = 97, h = 55;
  const std::string common = "render " + animatedRoom() + " --quiet --width 97 --height 55" +
                             " --aov z,normal --frames 5";
  ASSERT_EQ(run(common + " -o " + path("full.exr")).code, 0);
  const std::vector<PixelRect> tiles = {
      {0, 0, 41, 23}, {41, 0, w, 23}, {0, 23, 41, h}, {41, 23, w, h}};
  // A transparent background of the frame's channels, and each part pasted
  // at its own data window (oiiotool: the foreground below the background).
  std::string cmd = "oiiotool";
  for (size_t i = 0; i < tiles.size(); ++i) {
    const std::string part = path("p" + std::to_string(i) + ".exr");
    CliRun r = run(common + " --region " + regionArg(tiles[i]) + " -o " + part);
    ASSERT_EQ(r.code, 0) << r.err;
    cmd += " " + part;
    if (i == 0) {
      cmd += " --pattern constant:color=0,0,0,0,0,0,0,0 97x55 8"
             " --chnames R,G,B,A,Z,N.X,N.Y,N.Z -d float";
    } else {
      cmd += " --swap";
    }
    cmd += " --paste +0+0";
  }
  cmd += " -o " + path("oiio.exr") + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(sameExrPixels(path("oiio.exr"), path("full.exr")));
}

TEST_F(Assemble, RefusesGapsOverlapsOtherChannelsOtherFramesAndBrokenParts) {
  const std::string common = "render " + std::string(kRoom) + " --quiet --width 40 --height 24";
  auto part = [&](const std::string& name, const std::string& region, const std::string& extra) {
    CliRun r = run(common + extra + " --region " + region + " -o " + path(name));
    EXPECT_EQ(r.code, 0) << r.err;
    return path(name);
  };
  const std::string left = part("l.exr", "0,0,20,24", "");
  const std::string right = part("r.exr", "20,0,40,24", "");
  const std::string right_wide = part("rw.exr", "19,0,40,24", "");
  const std::string right_narrow = part("rn.exr", "21,0,40,24", "");
  const std::string right_z = part("rz.exr", "20,0,40,24", " --aov z");
  const std::string right_big = run(std::string("render ") + kRoom +
                                    " --quiet --width 41 --height 24 --region 20,0,41,24 -o " +
                                    path("rb.exr")).code == 0 ? path("rb.exr") : "";
  ASSERT_FALSE(right_big.empty());
  {
    const std::string bytes = slurp(right);
    std::ofstream(path("cut.exr"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string out = path("out.exr");
  ASSERT_EQ(run("assemble -o " + out + " " + left + " " + right).code, 0);
  fs::remove(out);

  struct Case {
    std::string parts;
    int code;
    const char* says;
  };
  const Case cases[] = {
      {left, 2, "cover"},
      {left + " " + right_narrow, 2, "pixel 20,0 is in none"},
      {left + " " + right_wide, 2, "overlap"},
      {left + " " + right + " " + right, 2, "overlap"},
      {left + " " + right_z, 2, "channels"},
      {left + " " + right_big, 2, "display window"},
      {left + " " + path("cut.exr"), 3, "cut.exr"},
      {left + " " + path("none.exr"), 3, "none.exr"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.parts);
    CliRun r = run("assemble -o " + out + " " + c.parts);
    EXPECT_EQ(r.code, c.code) << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  for (const char* args : {"assemble", "assemble -o x.exr", "assemble -o x.png a.exr",
                           "assemble a.exr", "assemble -o x.exr --frob a.exr"}) {
    SCOPED_TRACE(args);
    EXPECT_EQ(run(args).code, 2);
  }
  EXPECT_FALSE(anyTemporary());
}

TEST_F(Assemble, BadRegionsAreUsageErrorsAndWriteNothing) {
  const std::string common = std::string("render ") + kRoom + " --quiet --width 40 --height 24 -o " +
                             path("x.exr");
  for (const char* bad : {"--region 5,5,5,10", "--region 0,0,10", "--region -1,0,10,10",
                          "--region 10,0,5,10", "--region a,b,c,d", "--region 0,0,41,24",
                          "--region 0,0,40,25", "--region 0,0,10,10 --png " }) {
    SCOPED_TRACE(bad);
    std::string args = common + " " + bad;
    if (args.back() == ' ') args += path("x.png");
    CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_FALSE(fs::exists(path("x.exr")));
  }
}

}  // namespace
