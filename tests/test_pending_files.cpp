// PendingFiles: a frame's files are written, then put in place together or
// not at all; and the CLI writes a frame's EXR and PNG at once through one.

#include <sys/mount.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/image_output.h>

#include "temp_dir_test.h"
#include "test_frames_util.h"

namespace tessera {
namespace {

namespace fs = std::filesystem;

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

size_t temporaries(const fs::path& dir) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  return n;
}

// A small frame of random planes: every float differs, so a file holding
// other pixels cannot pass for it.
struct Planes {
  int width, height;
  std::vector<float> r, g, b;
  Planes(int w, int h, unsigned seed) : width(w), height(h), r(size_t(w) * h), g(r), b(r) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (size_t i = 0; i < r.size(); ++i) r[i] = u(rng), g[i] = u(rng), b[i] = u(rng);
  }
  std::vector<ImageChannel> channels() const {
    return {{"R", r.data(), ExrPixelType::Float},
            {"G", g.data(), ExrPixelType::Float},
            {"B", b.data(), ExrPixelType::Float}};
  }
  Status exr(const fs::path& p, PendingFiles* pending) const {
    ExrWriteOptions o;
    o.pending = pending;
    // Larger than the writer's 4 MiB writeback step when the frame is.
    return writeExr(p, width, height, channels(), o);
  }
  Status png(const fs::path& p, PendingFiles* pending, int threads = 0) const {
    PngWriteOptions o;
    o.pending = pending;
    o.threads = threads;
    return writePng(p, width, height, r.data(), g.data(), b.data(), {}, o);
  }
};

// The float pixels of channel `name` as read back by OpenEXR.
std::vector<float> channelOf(const ExrImage& image, const std::string& name) {
  for (const ExrChannelPixels& c : image.channels) {
    if (c.name != name) continue;
    std::vector<float> v(c.bytes.size() / sizeof(float));
    std::memcpy(v.data(), c.bytes.data(), v.size() * sizeof(float));
    return v;
  }
  return {};
}

class PendingFilesTest : public TempDirTest {};

TEST_F(PendingFilesTest, FilesAppearOnlyWhenPublished) {
  const Planes planes(1100, 1000, 1);  // a 13 MB EXR: several writeback steps
  const fs::path exr = dir_ / "a.exr", png = dir_ / "a.png";
  put(exr, "old exr");
  put(png, "old png");
  PendingFiles pending;
  ASSERT_TRUE(planes.exr(exr, &pending));
  ASSERT_TRUE(planes.png(png, &pending));
  EXPECT_EQ(pending.size(), 2u);
  EXPECT_EQ(contents(exr), "old exr");
  EXPECT_EQ(contents(png), "old png");
  EXPECT_EQ(temporaries(dir_), 2u);

  ASSERT_TRUE(pending.publish());
  EXPECT_EQ(pending.size(), 0u);
  EXPECT_EQ(temporaries(dir_), 0u);
  Expected<ExrImage> back = readExr(exr);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(channelOf(*back, "R"), planes.r);
  EXPECT_EQ(channelOf(*back, "G"), planes.g);
  EXPECT_EQ(channelOf(*back, "B"), planes.b);
  // Deferring changes no byte: the same files written at once.
  ASSERT_TRUE(planes.exr(dir_ / "now.exr", nullptr));
  ASSERT_TRUE(planes.png(dir_ / "now.png", nullptr));
  EXPECT_EQ(contents(exr), contents(dir_ / "now.exr"));
  EXPECT_EQ(contents(png), contents(dir_ / "now.png"));
}

TEST_F(PendingFilesTest, UnpublishedFilesAreRemovedAndTargetsKeepWhatTheyHeld) {
  const Planes planes(64, 48, 2);
  const fs::path exr = dir_ / "b.exr", png = dir_ / "b.png";
  put(exr, "old exr");
  {
    PendingFiles pending;
    ASSERT_TRUE(planes.exr(exr, &pending));
    ASSERT_TRUE(planes.png(png, &pending));
    EXPECT_EQ(temporaries(dir_), 2u);
  }  // a later write of the frame failed: nothing is published
  EXPECT_EQ(contents(exr), "old exr");
  EXPECT_FALSE(fs::exists(png));
  EXPECT_EQ(temporaries(dir_), 0u);
}

TEST_F(PendingFilesTest, PublishStopsAtAFileThatCannotBePlaced) {
  const Planes planes(32, 16, 3);
  const fs::path first = dir_ / "1.png", second = dir_ / "2.png", third = dir_ / "3.png";
  for (const fs::path& p : {first, second, third}) put(p, "old");
  PendingFiles pending;
  for (const fs::path& p : {first, second, third}) ASSERT_TRUE(planes.png(p, &pending));
  // The second target becomes a non-empty folder: a file cannot be renamed over it.
  fs::remove(second);
  fs::create_directories(second / "inside");
  const Status published = pending.publish();
  ASSERT_FALSE(published);
  EXPECT_EQ(published.error().kind, ErrorKind::Output);
  EXPECT_NE(published.error().message.find(second.string()), std::string::npos)
      << published.error().message;
  ASSERT_TRUE(planes.png(dir_ / "now.png", nullptr));
  EXPECT_EQ(contents(first), contents(dir_ / "now.png"));  // placed before the failure
  EXPECT_TRUE(fs::is_directory(second / "inside"));
  EXPECT_EQ(contents(third), "old");  // after it: removed, the target untouched
  EXPECT_EQ(temporaries(dir_), 0u);
}

TEST_F(PendingFilesTest, WritersOnSeveralThreadsShareOne) {
  const Planes planes(96, 40, 4);
  ASSERT_TRUE(planes.png(dir_ / "reference.png", nullptr, 1));
  const std::string reference = contents(dir_ / "reference.png");
  PendingFiles pending;
  constexpr int kThreads = 3, kEach = 8;
  std::vector<std::thread> writers;
  std::vector<int> failures(kThreads, 0);
  for (int t = 0; t < kThreads; ++t) {
    writers.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i) {
        const fs::path p = dir_ / ("t" + std::to_string(t) + "_" + std::to_string(i) + ".png");
        if (!planes.png(p, &pending, 2)) ++failures[size_t(t)];
      }
    });
  }
  for (std::thread& w : writers) w.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(failures[size_t(t)], 0) << "thread " << t;
  EXPECT_EQ(pending.size(), size_t(kThreads * kEach));
  ASSERT_TRUE(pending.publish());
  for (int t = 0; t < kThreads; ++t)
    for (int i = 0; i < kEach; ++i)
      EXPECT_EQ(contents(dir_ / ("t" + std::to_string(t) + "_" + std::to_string(i) + ".png")),
                reference);
  EXPECT_EQ(temporaries(dir_), 0u);
}

// SyncOnPublish: the writers hand their bytes to the kernel and leave the
// syncing to publish(), which may run on another thread (the CLI renders
// the next frame of a sequence meanwhile).
TEST_F(PendingFilesTest, SyncOnPublishPutsTheSameFilesInPlaceFromAnotherThread) {
  const Planes planes(700, 500, 5);
  const fs::path exr = dir_ / "c.exr", png = dir_ / "c.png";
  put(exr, "old exr");
  put(png, "old png");
  PendingFiles pending(PendingFiles::When::SyncOnPublish);
  ASSERT_TRUE(planes.exr(exr, &pending));
  ASSERT_TRUE(planes.png(png, &pending));
  EXPECT_EQ(contents(exr), "old exr");
  EXPECT_EQ(contents(png), "old png");
  EXPECT_EQ(temporaries(dir_), 2u);
  Status published;
  std::thread([&] { published = pending.publish(); }).join();
  ASSERT_TRUE(published) << published.error().message;
  EXPECT_EQ(temporaries(dir_), 0u);
  ASSERT_TRUE(planes.exr(dir_ / "now.exr", nullptr));
  ASSERT_TRUE(planes.png(dir_ / "now.png", nullptr));
  EXPECT_EQ(contents(exr), contents(dir_ / "now.exr"));
  EXPECT_EQ(contents(png), contents(dir_ / "now.png"));

  {  // never published: the open, unsynced files are removed
    PendingFiles unpublished(PendingFiles::When::SyncOnPublish);
    ASSERT_TRUE(planes.png(dir_ / "d.png", &unpublished));
    EXPECT_EQ(temporaries(dir_), 1u);
  }
  EXPECT_FALSE(fs::exists(dir_ / "d.png"));
  EXPECT_EQ(temporaries(dir_), 0u);
}

// The CLI: a frame whose PNG cannot be written leaves its EXR as it was
// (written one after the other, the EXR used to be replaced already).
class PendingFilesCli : public frames_test::CliFolder {};

TEST_F(PendingFilesCli, AFrameWhosePngFailsKeepsItsOldExr) {
  const fs::path tiny = dir_ / "tiny";
  fs::create_directories(tiny);
  if (::mount("tmpfs", tiny.c_str(), "tmpfs", 0, "size=8k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
  const fs::path exr = dir_ / "o.exr", png = tiny / "o.png";
  put(exr, "old exr");
  put(png, "old");  // one of the two pages: no room for a 256x256 frame's PNG
  const frames_test::CliRun r =
      run(std::string("render ") + frames_test::kRoom + " --width 256 --height 256 -o '" +
          exr.string() + "' --png '" + png.string() + "' --quiet");
  const std::string old_png = contents(png);
  const size_t tiny_temporaries = temporaries(tiny);
  ::umount(tiny.c_str());
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find(png.string()), std::string::npos) << r.err;
  EXPECT_EQ(contents(exr), "old exr");
  EXPECT_EQ(old_png, "old");
  EXPECT_EQ(tiny_temporaries, 0u);
  EXPECT_FALSE(anyTemporary());
}

// A sequence puts each frame in place while the next one renders: a frame
// that then fails (no room for its PNG) is still reported after the frame
// before it, which is in place, and leaves no temporary file. A small PNG
// fails when its writer hands its last bytes to the kernel, a larger one as
// it is written.
TEST_F(PendingFilesCli, ASequenceFrameThatFailsAfterItsPredecessorIsReportedInOrder) {
  const struct {
    int width, height;
    const char* tmpfs;
    size_t filler;  // bytes: what is left is room for the first frame's PNG alone
  } cases[] = {{48, 27, "size=8k", 4096}, {160, 90, "size=32k", 16384}};
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.width) + "x" + std::to_string(c.height));
    const fs::path tiny = dir_ / ("tiny" + std::to_string(c.width));
    fs::create_directories(tiny);
    if (::mount("tmpfs", tiny.c_str(), "tmpfs", 0, c.tmpfs) != 0)
      GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
    put(tiny / "filler", std::string(c.filler, 'x'));
    const std::string stem = "s" + std::to_string(c.width);
    const frames_test::CliRun r =
        run(std::string("render ") + frames_test::kRoom + " --width " + std::to_string(c.width) +
            " --height " + std::to_string(c.height) + " --frames 1-3 --continue-on-error -o '" +
            path(stem + ".####.exr") + "' --png '" + (tiny / (stem + ".####.png")).string() +
            "' --stats-jsonl '" + path(stem + ".jsonl") + "' --quiet");
    const bool first_png = fs::exists(tiny / (stem + ".0001.png"));
    const bool later_pngs =
        fs::exists(tiny / (stem + ".0002.png")) || fs::exists(tiny / (stem + ".0003.png"));
    const size_t tiny_temporaries = temporaries(tiny);
    ::umount(tiny.c_str());
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_TRUE(first_png);
    EXPECT_FALSE(later_pngs);
    EXPECT_EQ(tiny_temporaries, 0u);
    EXPECT_TRUE(fs::exists(path(stem + ".0001.exr")));
    EXPECT_FALSE(fs::exists(path(stem + ".0002.exr")));  // a frame writes all its files or none
    std::istringstream lines(contents(path(stem + ".jsonl")));
    std::vector<std::string> statuses;
    for (std::string line; std::getline(lines, line);)
      statuses.push_back(line.substr(0, line.find(",\"outputs\"")));
    ASSERT_EQ(statuses.size(), 3u) << contents(path(stem + ".jsonl"));
    EXPECT_NE(statuses[0].find("\"frame\":1,"), std::string::npos) << statuses[0];
    EXPECT_NE(statuses[0].find("rendered"), std::string::npos) << statuses[0];
    for (int i : {1, 2}) {
      EXPECT_NE(statuses[size_t(i)].find("\"frame\":" + std::to_string(i + 1) + ","),
                std::string::npos)
          << statuses[size_t(i)];
      EXPECT_NE(statuses[size_t(i)].find("failed"), std::string::npos) << statuses[size_t(i)];
    }
  }
  EXPECT_FALSE(anyTemporary());
}

TEST_F(PendingFilesCli, EveryFileOfAFrameIsWrittenAndNoTemporaryIsLeft) {
  const frames_test::CliRun r = run(std::string("render ") + frames_test::kRoom +
                                    " --width 64 --height 36 --shading phong,flat -o '" +
                                    path("f.exr") + "' --png '" + path("f.png") +
                                    "' --heatmap '" + path("heat.png") + "' --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(anyTemporary());
  const std::vector<std::string> names = files();
  const std::vector<std::string> expected = {"f.flat.exr", "f.flat.png", "f.phong.exr",
                                             "f.phong.png", "heat.png"};
  EXPECT_EQ(names, expected);
  for (const std::string& n : names) EXPECT_GT(fs::file_size(dir_ / n), 0u) << n;
  // Each variant's EXR holds its own image, read back whole.
  for (const char* n : {"f.flat.exr", "f.phong.exr"}) {
    Expected<ExrImage> back = readExr(dir_ / n);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->data_window.x1 - back->data_window.x0, 64) << n;
  }
}

}  // namespace
}  // namespace tessera
