// Frame lists (--frames), output patterns and the sequence options as
// parsed (app/frames.h, app/cli_options.h): the values and the usage errors.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/cli_options.h"
#include "app/frames.h"

namespace {

using namespace tessera;
using tessera::cli::framePath;
using tessera::cli::parseFrameSpec;

const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";

std::vector<int> range(int a, int b, int step = 1) {
  std::vector<int> v;
  for (int f = a; f <= b; f += step) v.push_back(f);
  return v;
}

TEST(FrameSpec, ParsesFramesRangesStepsListsAndNegatives) {
  struct Case {
    const char* spec;
    std::vector<int> frames;
  };
  const Case cases[] = {
      {"7", {7}},
      {"0", {0}},
      {"1-5", range(1, 5)},
      {"1-10x3", {1, 4, 7, 10}},
      {"1-100x2", range(1, 99, 2)},
      {"1-100", range(1, 100)},
      {"1,5,10-12", {1, 5, 10, 11, 12}},
      {"10,3,5", {10, 3, 5}},  // in the order given
      {"-5", {-5}},
      {"-3-1", {-3, -2, -1, 0, 1}},
      {"-10--8", {-10, -9, -8}},
      {"-6--1x2", {-6, -4, -2}},
      {"3-3", {3}},
      {"1-2x5", {1}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.spec);
    Expected<std::vector<int>> frames = parseFrameSpec(c.spec);
    ASSERT_TRUE(frames) << frames.error().message;
    EXPECT_EQ(*frames, c.frames);
  }
}

TEST(FrameSpec, RefusesMalformedSpecsWithAUsageError) {
  for (const char* spec :
       {"", ",", "1,", ",1", "a", "1-", "1--", "5-1", "-1--3", "1-5x0", "1-5x-1", "1-5x", "1x2",
        "1-5y2", "1,1", "1-3,2", "+3", "1.5", "1-5x1.5", "1 - 5", " 1", "1-2000000",
        "99999999999", "1-5x+2"}) {
    SCOPED_TRACE(spec);
    Expected<std::vector<int>> frames = parseFrameSpec(spec);
    ASSERT_FALSE(frames);
    EXPECT_EQ(frames.error().kind, ErrorKind::Usage);
    EXPECT_NE(frames.error().message.find("--frames"), std::string::npos);
  }
}

TEST(FramePattern, HashesAndPrintfPadNeverTruncate) {
  struct Case {
    const char* pattern;
    int frame;
    const char* path;
  };
  const Case cases[] = {
      {"out/beauty.####.exr", 7, "out/beauty.0007.exr"},
      {"out/beauty.####.exr", 0, "out/beauty.0000.exr"},
      {"out/beauty.####.exr", 12345, "out/beauty.12345.exr"},
      {"out/beauty.####.exr", -5, "out/beauty.-005.exr"},  // printf's %04d: the sign counts
      {"out/beauty.#.exr", 42, "out/beauty.42.exr"},
      {"out/beauty.%04d.exr", 7, "out/beauty.0007.exr"},
      {"out/beauty.%04d.exr", 123456, "out/beauty.123456.exr"},
      {"out/beauty.%04d.exr", -5, "out/beauty.-005.exr"},
      {"out/beauty.%d.exr", 7, "out/beauty.7.exr"},
      {"out/beauty.%d.exr", -7, "out/beauty.-7.exr"},
      {"out/##/b.###.exr", 3, "out/03/b.003.exr"},
      {"100%%/b.%02d.exr", 3, "100%/b.03.exr"},
      {"out/beauty.exr", 3, "out/beauty.exr"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.pattern);
    EXPECT_EQ(framePath(c.pattern, c.frame).string(), c.path);
  }
  EXPECT_TRUE(cli::hasFramePattern("b.####.exr"));
  EXPECT_TRUE(cli::hasFramePattern("b.%04d.exr"));
  EXPECT_TRUE(cli::hasFramePattern("b.%d.exr"));
  EXPECT_FALSE(cli::hasFramePattern("b.exr"));
  EXPECT_FALSE(cli::hasFramePattern("100%%.exr"));
  for (const char* bad : {"b%.exr", "b.%5d.exr", "b.%0d.exr", "b.%04x.exr", "b.%099d.exr",
                          "b.#################################.exr"}) {
    SCOPED_TRACE(bad);
    const Status s = cli::checkFramePattern(bad);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().kind, ErrorKind::Usage);
    EXPECT_NE(s.error().message.find(bad), std::string::npos);
  }
  EXPECT_TRUE(cli::checkFramePattern("b.####.exr"));
  EXPECT_TRUE(cli::checkFramePattern("b.%04d.exr"));
}

Expected<cli::Parsed> parse(std::vector<std::string> args) {
  args.insert(args.begin(), {"render", kRoom});
  return cli::parseCommandLine(args);
}

TEST(FrameOptions, SeveralFramesNeedAPatternInEveryOutput) {
  Expected<cli::Parsed> ok = parse({"--frames", "1-3", "-o", "b.####.exr", "--png", "b.%04d.png",
                                    "--fps", "25", "--skip-existing", "--continue-on-error"});
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(*ok->render.frames, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(ok->render.fps, 25.0);
  EXPECT_TRUE(ok->render.skip_existing);
  EXPECT_TRUE(ok->render.continue_on_error);
  // One frame needs no pattern.
  EXPECT_TRUE(parse({"--frames", "7", "-o", "b.exr"}));
  EXPECT_TRUE(parse({"--frames", "-7", "-o", "b.exr"}));
  Expected<cli::Parsed> t = parse({"--time", "1.25", "-o", "b.exr"});
  ASSERT_TRUE(t);
  EXPECT_EQ(*t->render.time, 1.25);
  const std::vector<std::vector<std::string>> bad = {
      {"--frames", "1-3", "-o", "b.exr"},                          // no pattern
      {"--frames", "1,2", "-o", "b.####.exr", "--png", "b.png"},  // one output without
      {"--frames", "1,2", "-o", "b.####.exr", "--stats", "s.json"},
      {"--frames", "1,2", "-o", "b.####.exr", "--heatmap", "h.png"},
      {"-o", "b.####.exr"},  // a pattern and nothing to fill it
      {"--time", "1", "-o", "b.%04d.exr"},
      {"--frames", "1-3", "--time", "1", "-o", "b.####.exr"},
      {"--frames", "1-3", "-o", "b.%5d.exr"},
      {"--frames", "x", "-o", "b.####.exr"},
      {"--frames", "1-3", "-o", "b.####.exr", "--fps", "0"},
      {"--frames", "1-3", "-o", "b.####.exr", "--fps", "-24"},
      {"--frames", "1-3", "-o", "b.####.exr", "--fps", "abc"},
      {"--frames", "1-3", "-o", "b.####.exr", "--fps", "inf"},
      {"--time", "nan", "-o", "b.exr"},
      {"--frames", "1-3", "-o", "b.####.exr", "--stats-jsonl", ""},
  };
  for (const auto& args : bad) {
    std::string trace;
    for (const std::string& arg : args) trace += arg + " ";
    SCOPED_TRACE(trace);
    Expected<cli::Parsed> p = parse(args);
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().kind, ErrorKind::Usage);
  }
}

}  // namespace
