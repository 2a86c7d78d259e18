// The tessera command line, run as a user would: exit codes, one-line
// messages on stderr, and the files it writes (or must not write).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tessera/gltf.h>

#include "reference/exr_planes.h"
#include "test_frames_util.h"
#include "reference/reference_renderer.h"

namespace fs = std::filesystem;

namespace {

using tessera::frames_test::CliRun;
using tessera::frames_test::kRoom;
using tessera::frames_test::slurp;

// The frame tests' scratch folder and CLI runner (tests/test_frames_util.h).
class Cli : public tessera::frames_test::CliFolder {
 protected:
  // Files in the test folder (the run's own stdout/stderr captures left out).
  size_t fileCount() const { return files().size(); }
};

bool isOneLine(const std::string& s) {
  return !s.empty() && s.back() == '\n' && s.find('\n') == s.size() - 1;
}

TEST_F(Cli, HelpListsCommandsAndExitCodes) {
  CliRun r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("tessera render"), std::string::npos);
  EXPECT_NE(r.out.find("exit codes"), std::string::npos);
  CliRun rh = run("render --help");
  EXPECT_EQ(rh.code, 0);
  for (const char* opt : {"--png", "--width", "--height", "--threads", "--tile", "--shading",
                          "--specular", "--aov", "--exposure", "--stats", "--quiet"}) {
    EXPECT_NE(rh.out.find(opt), std::string::npos) << opt;
  }
}

TEST_F(Cli, RefusesBadArgumentsWithUsageExitAndOneLine) {
  const std::string out = path("o.exr");
  const std::string cases[] = {
      "",
      "frobnicate",
      "render",
      std::string("render ") + kRoom,
      std::string("render ") + kRoom + " -o " + out + " --frobnicate",
      std::string("render ") + kRoom + " -o " + out + " --width 0",
      std::string("render ") + kRoom + " -o " + out + " --width -5",
      std::string("render ") + kRoom + " -o " + out + " --width abc",
      std::string("render ") + kRoom + " -o " + out + " --height 100000",
      std::string("render ") + kRoom + " -o " + out + " --threads 0",
      std::string("render ") + kRoom + " -o " + out + " --tile 3",
      std::string("render ") + kRoom + " -o " + out + " --shading plastic",
      std::string("render ") + kRoom + " -o " + out + " --specular cook",
      std::string("render ") + kRoom + " -o " + out + " --aov motion",
      std::string("render ") + kRoom + " -o " + out + " --exposure",
      std::string("render ") + kRoom + " -o " + path("o.tif"),
      std::string("render ") + kRoom + " -o " + out + " --camera no-such-camera",
      std::string("render ") + kRoom + " -o " + out + " --camera 7",
      std::string("render ") + kRoom + " -o " + out + " --fov 180",
      std::string("render ") + kRoom + " -o " + out + " --look-from 1,2",
      std::string("render ") + kRoom + " -o " + out + " --look-at 1,x,3",
  };
  for (const std::string& args : cases) {
    SCOPED_TRACE(args);
    CliRun r = run(args);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(isOneLine(r.err)) << r.err;
    EXPECT_EQ(r.err.rfind("tessera: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(Cli, MissingSceneIsASceneErrorNamingTheFile) {
  CliRun r = run("render " + path("nope.gltf") + " -o " + path("o.exr"));
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(isOneLine(r.err)) << r.err;
  EXPECT_NE(r.err.find("nope.gltf"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("o.exr")));
}

TEST_F(Cli, UnwritableOutputIsAnOutputErrorAndLeavesNoFile) {
  CliRun r = run(std::string("render ") + kRoom + " --quiet --width 32 --height 18 -o " +
              path("missing/o.exr"));
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(isOneLine(r.err)) << r.err;
  EXPECT_NE(r.err.find("missing/o.exr"), std::string::npos);
  EXPECT_EQ(fileCount(), 0u);
}

// --camera default with --fov, --look-from and --look-at: the EXR's colour
// and depth are the reference renderer's for the camera those options
// describe (docs/scene-conventions.md, "Default framing"): eye (0, 1, 8),
// looking at (0, 1, 0) with world +Y up, yfov 60 degrees, clip planes from
// dist = |centre - eye|. Was DefaultCameraTakesFovAndLookFromLookAt, which
// checked the exit code and that a file existed.
TEST_F(Cli, DefaultCameraOptionsGiveTheDocumentedView) {
  const std::string out = path("cam.exr");
  CliRun r = run(std::string("render ") + kRoom + " -o " + out +
                 " --quiet --width 80 --height 60 --aov z --camera default --fov 60"
                 " --look-from 0,1,8 --look-at 0,1,0");
  ASSERT_EQ(r.code, 0) << r.err;
  tessera::Expected<tessera::LoadedScene> loaded = tessera::loadGltf(kRoom);
  ASSERT_TRUE(loaded.ok());
  tessera::Scene scene = loaded->scene;
  // The camera the options describe, built here from the formulas.
  const glm::dvec3 eye(0, 1, 8), target(0, 1, 0);
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const tessera::MeshInstance& inst : scene.instances) {
    for (const tessera::Vec3& p : scene.meshes[inst.mesh].positions) {
      const glm::dvec3 w(glm::dmat4(inst.object_to_world) * glm::dvec4(glm::dvec3(p), 1.0));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
  }
  const glm::dvec3 centre = (lo + hi) / 2.0;
  const double radius = glm::length(hi - lo) / 2.0, dist = glm::length(centre - eye);
  const glm::dvec3 f = glm::normalize(target - eye), right = glm::normalize(glm::cross(f, {0, 1, 0}));
  const glm::dvec3 up = glm::cross(right, f);
  tessera::Camera cam;
  cam.yfov = float(60.0 * 3.14159265358979323846 / 180.0);
  cam.znear = float(std::max((dist - radius) / 2.0, std::max(dist, radius) * 1e-4));
  cam.zfar = float(1.5 * (dist + radius));
  cam.camera_to_world = tessera::Mat4(glm::dmat4(glm::dvec4(right, 0), glm::dvec4(up, 0),
                                                 glm::dvec4(-f, 0), glm::dvec4(eye, 1)));
  scene.camera = cam;
  reference::RefSettings s;
  s.width = 80;
  s.height = 60;
  const reference::RefFrame ref = reference::renderReference(scene, s);
  const reference::ExrPlanes exr = reference::readExr(out, {"R", "G", "B", "A", "Z"});
  ASSERT_EQ(exr.width, 80);
  ASSERT_EQ(exr.height, 60);
  size_t compared = 0, wrong = 0;
  for (size_t i = 0; i < ref.px.size(); ++i) {
    const reference::RefPixel& p = ref.px[i];
    if (p.ambiguous || ref.images[0].unsure[i]) continue;
    ASSERT_EQ(exr.planes.at("A")[i], p.covered ? 1.0f : 0.0f) << "pixel " << i;
    if (!p.covered) continue;
    ++compared;
    // Tolerances of tests/reference/compare.h: depth 4e-6 of itself, colour
    // 3e-4 relative plus 1e-4.
    const double z = exr.planes.at("Z")[i];
    if (std::abs(z - p.view_depth) > 4e-6 * p.view_depth) ++wrong;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      const double want = ref.images[0].rgb[i][c];
      if (std::abs(exr.planes.at(names[c])[i] - want) > 1e-4 + 3e-4 * std::abs(want)) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(compared, ref.px.size() / 2);
}

TEST_F(Cli, RendersExrPngAndStats) {
  CliRun r = run(std::string("render ") + kRoom + " -o " + path("room.exr") + " --png " +
              path("room.png") + " --width 96 --height 54 --threads 2 --aov z,normal --stats " +
              path("stats.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(path("room.exr")), 0u);
  EXPECT_GT(fs::file_size(path("room.png")), 0u);
  const nlohmann::json j = nlohmann::json::parse(slurp(path("stats.json")));
  EXPECT_EQ(j["width"], 96);
  EXPECT_EQ(j["height"], 54);
  EXPECT_EQ(j["threads"], 2);
  EXPECT_EQ(j["lights"], 4);
  EXPECT_EQ(j["triangles_in"], 26920);
  EXPECT_GT(j["triangles_drawn"].get<int>(), 0);
  for (const char* k : {"load", "gbuffer", "lighting", "post", "write", "total"}) {
    EXPECT_TRUE(j["timings_ms"][k].is_number()) << k;
  }
  EXPECT_EQ(fileCount(), 3u);  // no temporary files left behind
}

TEST_F(Cli, SeveralVariantsWriteOneFileEach) {
  CliRun r = run(std::string("render ") + kRoom + " --quiet -o " + path("f.exr") + " --png " +
              path("f.png") + " --width 64 --height 36 --shading phong,flat,toon,gouraud");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* v : {"phong", "flat", "toon", "gouraud"}) {
    EXPECT_TRUE(fs::exists(path(std::string("f.") + v + ".exr"))) << v;
    EXPECT_TRUE(fs::exists(path(std::string("f.") + v + ".png"))) << v;
  }
  EXPECT_FALSE(fs::exists(path("f.exr")));
  EXPECT_TRUE(r.err.empty()) << "--quiet printed: " << r.err;
}

TEST_F(Cli, CullingModesLightCountAovAndHeatmap) {
  for (const char* mode : {"none", "tiles", "clusters"}) {
    SCOPED_TRACE(mode);
    const std::string exr = path(std::string("c.") + mode + ".exr");
    CliRun r = run(std::string("render ") + kRoom + " --quiet --width 64 --height 36 --culling " +
                   mode + " --lighting-tile 8 --aov lightcount -o " + exr + " --heatmap " +
                   path(std::string("h.") + mode + ".png") + " --stats " + path("s.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(exr));
    EXPECT_GT(fs::file_size(path(std::string("h.") + mode + ".png")), 0u);
    const nlohmann::json j = nlohmann::json::parse(slurp(path("s.json")));
    EXPECT_GT(j["lights_per_pixel"].get<double>(), 0.0);
    EXPECT_LE(j["lights_per_pixel"].get<double>(), 4.0);  // the room has four lights
  }
  CliRun bad = run(std::string("render ") + kRoom + " --culling sometimes -o " + path("x.exr"));
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("culling"), std::string::npos);
  CliRun tile = run(std::string("render ") + kRoom + " --lighting-tile 64 -o " + path("x.exr"));
  EXPECT_EQ(tile.code, 2);
  EXPECT_FALSE(fs::exists(path("x.exr")));
}

}  // namespace
