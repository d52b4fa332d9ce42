#pragma once
// The kill-and-resume tests' common steps: start a run, wait for a checkpoint past a step,
// SIGKILL it, and read which checkpoint survived; resume it; forge a checkpoint whose scene
// section is another scene's and expect the resume to refuse it.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge/run/checkpointer.h"
#include "cli_runner.h"
#include "dem/core/checkpointable.h"
#include "dem/io/checkpoint_file.h"

namespace sandbridge::testing {

/// The cut-down consolidation case the resume and checkpoint tests share (the `--set` values on
/// cases/dem-box-consolidation): 200 grains in a 7 mm box consolidated to 5 %, then bonded
/// (random bond radii) and held for 3000 steps, in which a few bonds break. About 10,000 steps,
/// 2-3 s. The callers add their checkpoint interval.
inline std::vector<std::string> bonded_consolidation_sets() {
  return {"Sample/number of particles=200",
          "Sample/box size=0.007",
          "Consolidation/target stress z=3e5",
          "Equilibrium/stress tolerance=0.05",
          "Equilibrium/unbalanced force tolerance=0.05",
          "Hold/steps=3000",
          "Hold/bond the sample=true",
          "Parallel bond/normal stiffness=2e12",
          "Parallel bond/shear stiffness=2e12",
          "Parallel bond/normal strength=1e6",
          "Parallel bond/shear strength=1e6",
          "Parallel bond/radius multiplier min=0.5",
          "Parallel bond/radius multiplier max=1",
          "Parallel bond/gap tolerance=1e-5"};
}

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

/// `sandbridge run` on cases/`case_file` of the source tree, quiet, with a --set for each of
/// `sets` in their order.
inline std::vector<std::string> run_case_arguments(const std::string& case_file,
                                                   const std::vector<std::string>& sets) {
  std::vector<std::string> args = {
      "run", std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/" + case_file, "--quiet"};
  for (const auto& s : sets)
    args.insert(args.end(), {"--set", s});
  return args;
}

/// The same run killed twice: the steps of the newest checkpoint at each kill.
struct TwoKills {
  long first = -1, second = -1;
};

/// Starts `arguments` (checkpoints on) with its output in `dir` and kills it just after its first
/// checkpoint, then resumes it and kills it again after the checkpoint past `second_after` (past
/// the first kill's checkpoint when negative).
inline TwoKills kill_twice(std::vector<std::string> arguments, const std::filesystem::path& dir,
                           long second_after = -1) {
  arguments.insert(arguments.end(), {"--output", dir.string()});
  TwoKills kills;
  kills.first = kill_after_checkpoint(arguments, dir, -1);
  kills.second = kill_after_checkpoint({"run", "--resume", dir.string(), "--quiet"}, dir,
                                       second_after < 0 ? kills.first : second_after);
  return kills;
}

/// Runs `arguments` with its output in `dir` (--output dir).
inline CliResult run_into(const std::vector<std::string>& arguments,
                          const std::filesystem::path& dir) {
  return run_cli(shell_words(arguments) + " --output " + dir.string());
}

/// Runs `arguments` (checkpoints off) to the end with its output in `dir`, the reference a killed
/// run is compared with; `seconds` is its wall-clock time. Fails the test fatally when the run
/// fails: call it inside ASSERT_NO_FATAL_FAILURE.
inline void run_uninterrupted(const std::vector<std::string>& arguments,
                              const std::filesystem::path& dir, double& seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r = run_into(arguments, dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  seconds = seconds_since(t0);
  EXPECT_FALSE(std::filesystem::exists(dir / "checkpoints"));  // off by default
}

/// `sandbridge run --resume dir --quiet`.
inline CliResult resume(const std::filesystem::path& dir) {
  return run_cli("run --resume " + dir.string() + " --quiet");
}

inline void print_kill_and_resume_times(double straight_seconds, const TwoKills& kills,
                                        double resumed_seconds) {
  std::printf(
      "uninterrupted run %.2f s; killed at checkpoints of steps %ld and %ld; the last "
      "resumed run %.2f s\n",
      straight_seconds, kills.first, kills.second, resumed_seconds);
}

/// The "results" of run/summary.json.
inline nlohmann::json summary_results(const std::filesystem::path& run) {
  return nlohmann::json::parse(slurp(run / "summary.json"))["results"];
}

/// A scene section written to order, standing in for what another scene, or another layout of
/// this one, leaves in a checkpoint: save_checkpoint writes what the test needs; it is never read
/// back.
struct ForgedScene : sandbridge::dem::Checkpointable {
  std::string checkpoint_section() const override { return "scene"; }
  void load_checkpoint(const sandbridge::dem::SectionReader&) override {}
};

/// Makes `dir` the folder of a run with one checkpoint, named as `model` and with its header
/// (versions, parameters), whose only section is `scene`; then resumes it and expects the resume
/// to be refused with each of `fragments` in its output.
inline void expect_forged_checkpoint_refused(const std::filesystem::path& dir,
                                             const std::filesystem::path& model,
                                             const ForgedScene& scene,
                                             const std::vector<std::string>& fragments) {
  const sandbridge::dem::CheckpointHeader header = sandbridge::dem::read_checkpoint_header(model);
  std::filesystem::create_directories(dir / "checkpoints");
  std::ofstream(dir / "parameters.prm") << header.parameters;
  sandbridge::dem::write_checkpoint(dir / "checkpoints" / model.filename(), header, {&scene});
  const CliResult r = resume(dir);
  EXPECT_NE(r.exit_code, 0) << r.output;
  for (const auto& f : fragments)
    EXPECT_NE(r.output.find(f), std::string::npos) << dir.filename() << ": " << r.output;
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
