// Shared by the frame-sequence, signal and assemble tests: a scratch
// folder, running the CLI, and EXRs read back.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <tessera/image_output.h>

#ifndef TESSERA_CLI_PATH
#define TESSERA_CLI_PATH ""
#endif

namespace tessera::frames_test {

namespace fs = std::filesystem;

inline const char* kRoom = TESSERA_SOURCE_DIR "/assets/default/room.gltf";

// The animated default scene once it exists (issue 14 item 1), else the room.
inline std::string animatedRoom() {
  const fs::path animated = TESSERA_SOURCE_DIR "/assets/default/room_animated.gltf";
  return fs::exists(animated) ? animated.string() : std::string(kRoom);
}

struct CliRun {
  int code;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CliFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(TESSERA_CLI_PATH).empty()) GTEST_SKIP() << "the CLI is not built";
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tessera-frames-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / ".stdout.txt", err = dir_ / ".stderr.txt";
    const std::string cmd = std::string("'") + TESSERA_CLI_PATH + "' " + args + " >'" +
                            out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Names in the folder, the CLI's captured output left out.
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (n != ".stdout.txt" && n != ".stderr.txt") names.push_back(n);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  bool anyTemporary() const {
    for (const std::string& n : files()) {
      if (n.find(".tmp-") != std::string::npos) return true;
    }
    return false;
  }

  fs::path dir_;
};

// Both EXRs hold the same windows and channels, bit for bit.
inline ::testing::AssertionResult sameExrPixels(const fs::path& a, const fs::path& b) {
  Expected<ExrImage> x = readExr(a), y = readExr(b);
  if (!x) return ::testing::AssertionFailure() << x.error().message;
  if (!y) return ::testing::AssertionFailure() << y.error().message;
  if (!(x->display_window == y->display_window) || !(x->data_window == y->data_window))
    return ::testing::AssertionFailure() << a << " and " << b << " have other windows";
  if (x->channels.size() != y->channels.size())
    return ::testing::AssertionFailure() << a << " and " << b << " have other channels";
  for (size_t c = 0; c < x->channels.size(); ++c) {
    if (x->channels[c].name != y->channels[c].name || x->channels[c].type != y->channels[c].type)
      return ::testing::AssertionFailure() << "channel " << x->channels[c].name << " differs";
    if (x->channels[c].bytes != y->channels[c].bytes)
      return ::testing::AssertionFailure()
             << "channel " << x->channels[c].name << " of " << a << " and " << b << " differs";
  }
  return ::testing::AssertionSuccess();
}

}  // namespace tessera::frames_test
