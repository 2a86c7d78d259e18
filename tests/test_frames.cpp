// Frame sequences on the command line (issue 14): --frames, output patterns,
// --skip-existing, --continue-on-error, --stats-jsonl, and a sequence's
// frames against the same frames rendered alone.
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_frames_util.h"

namespace {

using namespace tessera;
using namespace tessera::frames_test;

class Frames : public CliFolder {};

TEST_F(Frames, SeveralFramesWithoutAPatternAreAUsageErrorAndWriteNothing) {
  CliRun r = run(std::string("render ") + kRoom + " --quiet --width 32 --height 18 --frames 1-3 -o " +
                 path("b.exr"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("frame pattern"), std::string::npos) << r.err;
  EXPECT_TRUE(files().empty());
}

std::string timeArg(int frame, double fps) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", double(frame) / fps);
  return buf;
}

TEST_F(Frames, SequenceFramesEqualTheSameFramesRenderedAlone) {
  const std::string scene = animatedRoom();
  const std::string common = "render " + scene + " --quiet --width 80 --height 45 --aov z,normal";
  CliRun seq = run(common + " --threads 2 --frames 1-4 -o " + path("b.####.exr"));
  ASSERT_EQ(seq.code, 0) << seq.err;
  EXPECT_EQ(files(), (std::vector<std::string>{"b.0001.exr", "b.0002.exr", "b.0003.exr",
                                               "b.0004.exr"}));
  for (int f : {1, 3, 4}) {
    SCOPED_TRACE(f);
    const std::string alone = path("alone." + std::to_string(f) + ".exr");
    CliRun one = run(common + " --threads 1 --frames " + std::to_string(f) + " -o " + alone);
    ASSERT_EQ(one.code, 0) << one.err;
    char name[32];
    std::snprintf(name, sizeof name, "b.%04d.exr", f);
    EXPECT_TRUE(sameExrPixels(path(name), alone));
    // --time names the same instant as frame / fps.
    const std::string timed = path("time." + std::to_string(f) + ".exr");
    CliRun t = run(common + " --time " + timeArg(f, 24.0) + " -o " + timed);
    ASSERT_EQ(t.code, 0) << t.err;
    EXPECT_TRUE(sameExrPixels(path(name), timed));
  }
  if (scene != kRoom) {
    // The animated scene moves: frames of the sequence differ.
    EXPECT_FALSE(sameExrPixels(path("b.0001.exr"), path("b.0004.exr")));
  }
}

std::vector<nlohmann::json> jsonLines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

TEST_F(Frames, StatsJsonLinesAndAProgressLinePerFrame) {
  CliRun r = run(std::string("render ") + kRoom + " --width 32 --height 18 --frames 2,-1,5 --fps 10" +
                 " -o " + path("b.####.exr") + " --stats-jsonl -");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<nlohmann::json> lines = jsonLines(r.out);
  ASSERT_EQ(lines.size(), 3u) << r.out;
  const int frames[] = {2, -1, 5};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(lines[i]["frame"], frames[i]);
    EXPECT_DOUBLE_EQ(lines[i]["time"].get<double>(), frames[i] / 10.0);
    EXPECT_EQ(lines[i]["status"], "rendered");
    EXPECT_EQ(lines[i]["stats"]["width"], 32);
    EXPECT_EQ(lines[i]["stats"]["lights"], 4);
    ASSERT_EQ(lines[i]["outputs"].size(), 1u);
    EXPECT_TRUE(fs::exists(lines[i]["outputs"][0].get<std::string>()));
    EXPECT_NE(r.err.find("frame " + std::to_string(frames[i]) + " [" + std::to_string(i + 1) +
                         "/3]"),
              std::string::npos)
        << r.err;
  }
  EXPECT_TRUE(fs::exists(path("b.-001.exr")));
  // A file appends.
  CliRun again = run(std::string("render ") + kRoom + " --quiet --width 32 --height 18 --frames 7" +
                     " -o " + path("c.exr") + " --stats-jsonl " + path("s.jsonl"));
  ASSERT_EQ(again.code, 0) << again.err;
  again = run(std::string("render ") + kRoom + " --quiet --width 32 --height 18 --frames 8" +
              " -o " + path("c.exr") + " --stats-jsonl " + path("s.jsonl"));
  ASSERT_EQ(again.code, 0) << again.err;
  const std::vector<nlohmann::json> appended = jsonLines(slurp(path("s.jsonl")));
  ASSERT_EQ(appended.size(), 2u);
  EXPECT_EQ(appended[0]["frame"], 7);
  EXPECT_EQ(appended[1]["frame"], 8);
}

TEST_F(Frames, SkipExistingKeepsCompleteFramesAndRendersTruncatedOnesAgain) {
  const std::string cmd = std::string("render ") + kRoom +
                          " --quiet --width 48 --height 27 --aov z --frames 1-4 -o " +
                          path("b.####.exr");
  ASSERT_EQ(run(cmd).code, 0);
  const std::string original2 = slurp(path("b.0002.exr"));
  // Frame 2 cut short, frame 3 only a header's worth, frame 4 gone; frame 1
  // marked so a rewrite would show.
  fs::resize_file(path("b.0002.exr"), original2.size() - 64);
  fs::resize_file(path("b.0003.exr"), 200);
  fs::remove(path("b.0004.exr"));
  const auto stamp = fs::last_write_time(path("b.0001.exr")) - std::chrono::hours(1);
  fs::last_write_time(path("b.0001.exr"), stamp);

  CliRun r = run(cmd + " --skip-existing --stats-jsonl " + path("s.jsonl"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<nlohmann::json> lines = jsonLines(slurp(path("s.jsonl")));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["status"], "skipped");
  EXPECT_EQ(lines[1]["status"], "rendered");
  EXPECT_EQ(lines[2]["status"], "rendered");
  EXPECT_EQ(lines[3]["status"], "rendered");
  EXPECT_EQ(fs::last_write_time(path("b.0001.exr")), stamp);
  EXPECT_EQ(slurp(path("b.0002.exr")), original2);
  for (const char* f : {"b.0002.exr", "b.0003.exr", "b.0004.exr"})
    EXPECT_TRUE(readExr(path(f))) << f;

  // Other channels than asked for: rendered again, not skipped.
  CliRun more = run(cmd + " --skip-existing --aov z,normal --stats-jsonl -");
  ASSERT_EQ(more.code, 0) << more.err;
  for (const nlohmann::json& j : jsonLines(more.out)) EXPECT_EQ(j["status"], "rendered");
}

// A frame's own lines (here the exposure it chose) come with its progress
// line, after the frame before it, though that one is still being put in
// place while this one renders.
TEST_F(Frames, EachFramesMessagesComeInFrameOrder) {
  CliRun r = run(std::string("render ") + kRoom + " --width 32 --height 18 --frames 1-4" +
                 " --exposure auto -o " + path("b.####.exr") + " --png " + path("b.####.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> kinds;
  std::istringstream lines(r.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("exposure auto", 0) == 0) kinds.push_back("exposure");
    if (line.rfind("frame ", 0) == 0) kinds.push_back(line.substr(0, line.find(' ', 6)));
  }
  const std::vector<std::string> want = {"exposure", "frame 1", "exposure", "frame 2",
                                         "exposure", "frame 3", "exposure", "frame 4"};
  EXPECT_EQ(kinds, want) << r.err;
}

TEST_F(Frames, ContinueOnErrorRendersTheRestAndNamesTheFailedFrames) {
  // A folder where frame 2's file should go: that frame cannot be written.
  fs::create_directory(path("b.0002.exr"));
  fs::create_directory(path("b.0004.exr"));
  const std::string cmd = std::string("render ") + kRoom +
                          " --quiet --width 32 --height 18 --frames 1-5 -o " + path("b.####.exr");
  CliRun stop = run(cmd);
  EXPECT_EQ(stop.code, 4);
  EXPECT_NE(stop.err.find("b.0002.exr"), std::string::npos) << stop.err;
  EXPECT_NE(stop.err.find("frame 2"), std::string::npos) << stop.err;
  EXPECT_TRUE(fs::exists(path("b.0001.exr")));
  EXPECT_FALSE(fs::exists(path("b.0003.exr")));  // stopped at the first failure

  CliRun go = run(cmd + " --continue-on-error --stats-jsonl " + path("s.jsonl"));
  EXPECT_EQ(go.code, 4);
  EXPECT_NE(go.err.find("2 of 5 frames failed: 2, 4"), std::string::npos) << go.err;
  for (const char* f : {"b.0001.exr", "b.0003.exr", "b.0005.exr"})
    EXPECT_TRUE(readExr(path(f))) << f;
  const std::vector<nlohmann::json> lines = jsonLines(slurp(path("s.jsonl")));
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[1]["status"], "failed");
  EXPECT_EQ(lines[1]["exit_code"], 4);
  EXPECT_EQ(lines[3]["status"], "failed");
  EXPECT_EQ(lines[4]["status"], "rendered");
  EXPECT_FALSE(anyTemporary());
}

}  // namespace
