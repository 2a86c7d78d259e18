// --memory-budget through the CLI, in both directions. The default budget is
// half of what the process may allocate; an address-space limit (ulimit -v)
// lowers that, so a 4K frame (about 829 MiB by the estimate) is refused by
// default under a 1.5 GiB limit (default budget about 780 MiB), renders when
// the flag raises the budget above it, and is refused again when the flag
// lowers the budget below it without any limit.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sanitized.h"

namespace {

namespace fs = std::filesystem;

using tessera::testing::kSanitized;

struct CliResult {
  int code;
  std::string err;
};

class MemoryBudgetCli : public ::testing::Test {
 protected:
  void SetUp() override {
#ifndef TESSERA_CLI_PATH
    GTEST_SKIP() << "the CLI is not built";
#endif
    dir_ = fs::temp_directory_path() / ("tessera-budget-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // `limit_kb` > 0 runs the CLI under ulimit -v of that many KiB.
  CliResult render4k(const std::string& flags, long limit_kb) {
#ifdef TESSERA_CLI_PATH
    const fs::path err = dir_ / "err.txt";
    std::ostringstream cmd;
    cmd << "sh -c '";
    if (limit_kb > 0) cmd << "ulimit -v " << limit_kb << "; ";
    cmd << "exec \"" << TESSERA_CLI_PATH << "\" render \"" << TESSERA_SOURCE_DIR
        << "/assets/default/room.gltf\" --quiet --width 3840 --height 2160 -o \""
        << (dir_ / "out.exr").string() << "\" " << flags << "' 2>\"" << err.string() << "\"";
    const int status = std::system(cmd.str().c_str());
    std::ifstream in(err);
    std::stringstream text;
    text << in.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
#else
    (void)flags;
    (void)limit_kb;
    return {-1, {}};
#endif
  }

  fs::path dir_;
};

// 840 MiB of address space: the default budget, half of it, is below the
// 4K frame's estimate (449 MiB: a 40-byte G-buffer pixel and a 16-byte
// image pixel), which the frame then fits in.
constexpr long kLimitKb = 860000;

TEST_F(MemoryBudgetCli, TheFlagRaisesTheBudgetAboveTheDefault) {
  if (kSanitized) GTEST_SKIP() << "a sanitizer reserves terabytes of address space: no ulimit -v";
  const CliResult refused = render4k("", kLimitKb);
  EXPECT_EQ(refused.code, 5) << refused.err;
  EXPECT_NE(refused.err.find("over the memory budget"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("room.gltf"), std::string::npos) << "names the scene: " << refused.err;
  EXPECT_NE(refused.err.find("--memory-budget"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.exr"));

  const CliResult raised = render4k("--memory-budget 700", kLimitKb);
  EXPECT_EQ(raised.code, 0) << raised.err;
  EXPECT_TRUE(fs::exists(dir_ / "out.exr"));
}

TEST_F(MemoryBudgetCli, TheFlagLowersTheBudgetBelowTheFrame) {
  const CliResult lowered = render4k("--memory-budget 300", 0);
  EXPECT_EQ(lowered.code, 5) << lowered.err;
  EXPECT_NE(lowered.err.find("over the memory budget of 300 MiB"), std::string::npos)
      << lowered.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.exr"));
}

}  // namespace
