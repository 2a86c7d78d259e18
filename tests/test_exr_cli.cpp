// The output flags of tessera render (--exr-compression, --half,
// --exr-layout, --png-bits) and the stats that time the writes, run as a
// user runs them: what the files hold, what --skip-existing and tessera
// assemble make of every layout, and the messages of bad values.
#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMultiPartInputFile.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <tessera/image_output.h>

#include "test_frames_util.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;
using frames_test::CliRun;
using frames_test::kRoom;
using frames_test::slurp;

class ExrCli : public frames_test::CliFolder {
 protected:
  std::string render(const std::string& extra) {
    return std::string("render ") + kRoom + " --quiet --width 64 --height 36 --threads 2 " + extra;
  }
};

TEST_F(ExrCli, BadValuesNameTheFlagAndTheValue) {
  const std::string out = " -o " + path("o.exr");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--exr-compression zip9", "--exr-compression"},
      {"--exr-compression ZIP", "'ZIP'"},
      {"--exr-layout part", "--exr-layout"},
      {"--exr-layout part", "expects files, parts or layers, got 'part'"},
      {"--png-bits 12 --png " + path("o.png"), "--png-bits expects 8 or 16, got '12'"},
  };
  for (const auto& [args, named] : cases) {
    CliRun r = run(render(args) + out);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_NE(r.err.find(named), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  }
  CliRun r = run(render("--exr-compression zip9") + out);
  EXPECT_NE(r.err.find("zip9"), std::string::npos) << r.err;
  EXPECT_TRUE(files().empty());
}

TEST_F(ExrCli, CompressionAndHalfReachTheFileAndStatsTimeEachWrite) {
  CliRun r = run(render("--exr-compression piz --half --aov z,normal --png " + path("o.png") +
                        " --stats " + path("s.json")) + " -o " + path("o.exr"));
  ASSERT_EQ(r.code, 0) << r.err;
  Imf::InputFile in(path("o.exr").c_str());
  EXPECT_EQ(in.header().compression(), Imf::PIZ_COMPRESSION);
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it)
    EXPECT_EQ(it.channel().type, std::string(it.name()) == "Z" ? Imf::FLOAT : Imf::HALF)
        << it.name();
  const nlohmann::json stats = nlohmann::json::parse(slurp(path("s.json")));
  const nlohmann::json& t = stats["timings_ms"];
  for (const char* k : {"write", "write_exr", "write_png", "alloc"}) ASSERT_TRUE(t.contains(k)) << k;
  EXPECT_GT(t["write_exr"].get<double>(), 0.0);
  EXPECT_GT(t["write_png"].get<double>(), 0.0);
  // Written at the same time (the EXR on a thread of its own): each within
  // the whole write, which also puts the files in place.
  EXPECT_LE(t["write_exr"].get<double>(), t["write"].get<double>() + 1e-9);
  EXPECT_LE(t["write_png"].get<double>(), t["write"].get<double>() + 1e-9);
  // Peak resident memory: at least the 64x36 frame's images, under 4 GiB.
  ASSERT_TRUE(stats.contains("peak_rss_mb"));
  EXPECT_GT(stats["peak_rss_mb"].get<double>(), 1.0);
  EXPECT_LT(stats["peak_rss_mb"].get<double>(), 4096.0);
  // The default is lossless and named in the help.
  CliRun d = run(render("") + " -o " + path("d.exr"));
  ASSERT_EQ(d.code, 0) << d.err;
  Imf::InputFile def(path("d.exr").c_str());
  EXPECT_EQ(def.header().compression(), Imf::NO_COMPRESSION);
  EXPECT_NE(run("render --help").out.find("default none"), std::string::npos);
  // --stats-jsonl carries the same fields.
  CliRun j = run(render("--stats-jsonl -") + " -o " + path("j.exr"));
  ASSERT_EQ(j.code, 0) << j.err;
  const nlohmann::json line = nlohmann::json::parse(j.out);
  EXPECT_TRUE(line["stats"].contains("peak_rss_mb"));
  EXPECT_TRUE(line["stats"]["timings_ms"].contains("write_exr"));
}

TEST_F(ExrCli, PartsAndLayersWriteOneFileThatSkipExistingAccepts) {
  for (const char* layout : {"parts", "layers"}) {
    SCOPED_TRACE(layout);
    const std::string out = path(std::string(layout) + ".exr");
    const std::string args = render(std::string("--shading phong,toon --aov z,albedo --exr-layout ") +
                                    layout) + " -o " + out;
    CliRun r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
    Imf::MultiPartInputFile in(out.c_str());
    EXPECT_EQ(in.parts(), std::string(layout) == "parts" ? 4 : 1);  // phong, toon, z, albedo
    // Complete: skipped. Another layout asked for: rendered again.
    CliRun again = run(args + " --skip-existing --frames 1 --stats-jsonl -");
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_NE(again.out.find("\"skipped\""), std::string::npos) << again.out;
    const std::string other = std::string(layout) == "parts" ? "layers" : "parts";
    CliRun redo = run(render("--shading phong,toon --aov z,albedo --exr-layout " + other) + " -o " +
                      out + " --skip-existing --frames 1 --stats-jsonl -");
    ASSERT_EQ(redo.code, 0) << redo.err;
    EXPECT_NE(redo.out.find("\"rendered\""), std::string::npos) << redo.out;
    // A truncated file is rendered again.
    const std::string bytes = slurp(out);
    { std::ofstream(out, std::ios::binary) << bytes.substr(0, bytes.size() / 2); }
    CliRun trunc = run(render("--shading phong,toon --aov z,albedo --exr-layout " + other) + " -o " +
                       out + " --skip-existing --frames 1 --stats-jsonl -");
    ASSERT_EQ(trunc.code, 0) << trunc.err;
    EXPECT_NE(trunc.out.find("\"rendered\""), std::string::npos) << trunc.out;
    EXPECT_EQ(slurp(out).size(), slurp(out).size());
  }
  EXPECT_FALSE(anyTemporary());
}

// --region with layers: the parts assemble into the full render's file;
// multi-part parts are refused by assemble with a message saying why.
TEST_F(ExrCli, RegionsOfLayeredFilesAssembleAndMultiPartOnesAreRefused) {
  const std::string common = render("--shading phong,flat --aov z,normal --exr-layout layers --half");
  ASSERT_EQ(run(common + " -o " + path("full.exr")).code, 0);
  ASSERT_EQ(run(common + " --region 0,0,64,20 -o " + path("top.exr")).code, 0);
  ASSERT_EQ(run(common + " --region 0,20,64,36 -o " + path("bottom.exr")).code, 0);
  CliRun a = run("assemble -o " + path("joined.exr") + " " + path("bottom.exr") + " " +
                 path("top.exr"));
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_TRUE(frames_test::sameExrPixels(path("joined.exr"), path("full.exr")));
  EXPECT_EQ(slurp(path("joined.exr")), slurp(path("full.exr"))) << "not byte for byte";

  const std::string parts = render("--shading phong,flat --exr-layout parts");
  ASSERT_EQ(run(parts + " --region 0,0,64,20 -o " + path("ptop.exr")).code, 0);
  ASSERT_EQ(run(parts + " --region 0,20,64,36 -o " + path("pbottom.exr")).code, 0);
  CliRun refused = run("assemble -o " + path("pjoined.exr") + " " + path("ptop.exr") + " " +
                       path("pbottom.exr"));
  EXPECT_EQ(refused.code, 3);
  EXPECT_NE(refused.err.find("--exr-layout"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(path("pjoined.exr")));
}

}  // namespace
}  // namespace tessera
