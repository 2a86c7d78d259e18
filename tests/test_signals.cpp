// SIGTERM and SIGINT to a rendering CLI (what scancel, preemption and time
// limits send): the sequence stops, the exit code says which signal, the
// frames already written stay whole, and no temporary file is left.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "test_frames_util.h"

extern char** environ;

namespace {

using namespace tessera;
using namespace tessera::frames_test;

class Signals : public CliFolder {
 protected:
  // Starts a long sequence in the background; returns its pid.
  pid_t start() {
    const std::string cli = TESSERA_CLI_PATH, out = path("b.####.exr");
    std::vector<std::string> args = {cli, "render", kRoom, "--quiet", "--width", "480",
                                     "--height", "270", "--aov", "z,normal,position,albedo",
                                     "--frames", "1-100000", "-o", out};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, path(".stderr.txt").c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, cli.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    EXPECT_EQ(rc, 0);
    return pid;
  }

  // Waits (up to two minutes) until `name` exists in the folder.
  bool waitFor(const std::string& name) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(2);
    while (std::chrono::steady_clock::now() < deadline) {
      if (fs::exists(path(name))) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  int exitCode(pid_t pid) {
    int status = 0;
    EXPECT_EQ(waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1000 - WTERMSIG(status);
  }

  // Every frame file reads back whole; returns how many there are.
  size_t checkFrames() {
    size_t frames = 0;
    for (const std::string& n : files()) {
      if (n.rfind("b.", 0) != 0) continue;
      ++frames;
      Expected<ExrImage> image = readExr(path(n));
      EXPECT_TRUE(image) << image.error().message;
    }
    return frames;
  }

  // One round: a fresh sequence, stopped `delay` after its first frame is
  // in place by `signals` SIGTERMs; the run must exit 143 with every frame
  // whole and no temporary file.
  void stopRound(std::chrono::milliseconds delay, int signals) {
    for (const std::string& n : files()) fs::remove(path(n));
    const pid_t pid = start();
    ASSERT_GT(pid, 0);
    ASSERT_TRUE(waitFor("b.0001.exr"));
    std::this_thread::sleep_for(delay);
    ASSERT_EQ(kill(pid, SIGTERM), 0);
    for (int s = 1; s < signals; ++s) kill(pid, SIGTERM);
    EXPECT_EQ(exitCode(pid), 143) << slurp(path(".stderr.txt"));
    EXPECT_FALSE(anyTemporary());
    EXPECT_GE(checkFrames(), 1u);
  }
};

TEST_F(Signals, SigtermStopsTheSequenceWith143AndLeavesNoTemporaryFile) {
  const pid_t pid = start();
  ASSERT_GT(pid, 0);
  // Stop it while frame 2 or 3 is in hand: rendering or being written.
  ASSERT_TRUE(waitFor("b.0002.exr"));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(exitCode(pid), 143) << slurp(path(".stderr.txt"));
  const std::string err = slurp(path(".stderr.txt"));
  EXPECT_NE(err.find("stopped by SIGTERM"), std::string::npos) << err;
  EXPECT_FALSE(anyTemporary());
  const size_t frames = checkFrames();
  EXPECT_GE(frames, 2u);
  EXPECT_LT(frames, 100u);
}

TEST_F(Signals, SigintStopsTheSequenceWith130) {
  const pid_t pid = start();
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitFor("b.0001.exr"));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  EXPECT_EQ(exitCode(pid), 130);
  EXPECT_FALSE(anyTemporary());
  EXPECT_GE(checkFrames(), 1u);
}

// A sequence puts each frame in place while the next renders: a signal at
// any point of that (the first only asks the run to stop) lets the frame in
// hand go in place whole, and the run stops with the signal's code.
TEST_F(Signals, ASignalWhileAFrameGoesInPlaceStillStopsWith143) {
  for (int round = 0; round < 6; ++round) {
    SCOPED_TRACE(round);
    stopRound(std::chrono::milliseconds(9 * round), 1);
  }
}

TEST_F(Signals, ASecondSignalExitsAtOnceAndStillRemovesTheTemporaryFiles) {
  // Many rounds, so that some second signals land during a write.
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE(round);
    stopRound(std::chrono::milliseconds(7 * round), 2);
  }
}

}  // namespace
