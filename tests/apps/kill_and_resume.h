#pragma once
// The kill-and-resume tests' common steps: start a run, wait for a checkpoint past a step,
// SIGKILL it, and read which checkpoint survived.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/run/checkpointer.h"
#include "cli_runner.h"

namespace sandbridge::testing {

/// The arguments as one shell line, each in single quotes.
inline std::string shell_words(const std::vector<std::string>& args) {
  std::string line;
  for (const auto& a : args)
    line += (line.empty() ? "'" : " '") + a + "'";
  return line;
}

/// Step of the newest complete checkpoint in run_dir (from its name), -1 when there is none.
inline long newest_step(const std::filesystem::path& run_dir) {
  const std::filesystem::path file = sandbridge::bridge::newest_checkpoint(run_dir);
  if (file.empty())
    return -1;
  return std::stol(file.filename().string().substr(std::strlen("checkpoint_"), 12));
}

/// Starts `arguments`, waits until the run in `dir` has a checkpoint past `after_step`, kills
/// it with SIGKILL and returns the newest checkpoint's step then.
inline long kill_after_checkpoint(const std::vector<std::string>& arguments,
                                  const std::filesystem::path& dir, long after_step) {
  const pid_t pid = start_cli(arguments);
  EXPECT_GT(pid, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while (newest_step(dir) <= after_step && seconds_since(t0) < 60.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended before it could be killed";
  ::kill(pid, SIGKILL);
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  EXPECT_FALSE(std::filesystem::exists(dir / "summary.json"));
  return newest_step(dir);
}

/// A fresh folder per test, `dir_`, removed after it, and the plots turned off (an empty
/// plotting script): they are not what the kill-and-resume tests check, and cost seconds a run.
class RunFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name = std::string("sandbridge-") + test->test_suite_name() + "-" +
                             test->name() + "-" + std::to_string(::getpid());
    const std::filesystem::path no_plot =
        std::filesystem::temp_directory_path() / (name + "-no-plot.py");
    std::ofstream(no_plot) << "\n";
    ::setenv("SANDBRIDGE_PLOT_SCRIPT", no_plot.c_str(), 1);
    dir_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

}  // namespace sandbridge::testing
