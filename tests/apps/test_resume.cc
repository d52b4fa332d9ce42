// `sandbridge run --resume`: a small dem-box-consolidation case (consolidation, then bonding
// and a hold) is killed with SIGKILL after its first checkpoint, resumed, and must end with the
// same summary numbers, history and final particle state, bit for bit, as a run that was never
// interrupted; the kill may lose at most one checkpoint interval. And the refusals: no
// checkpoint, changed parameters, another program version, a finished run.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include "cli_runner.h"
#include "kill_and_resume.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "bridge/run/checkpointer.h"
#include "dem/io/checkpoint_file.h"
#include "dem/io/particle_snapshot.h"

namespace fs = std::filesystem;

namespace {

using sandbridge::testing::run_cli;
using sandbridge::testing::seconds_since;
using sandbridge::testing::slurp;
using sandbridge::testing::start_cli;
using Result = sandbridge::testing::CliResult;

constexpr double kCheckpointSeconds = 0.3;

// The shared cut-down consolidation case (kill_and_resume.h) with a checkpoint every 0.3 s of
// wall-clock time.
std::string case_arguments() {
  std::vector<std::string> sets = sandbridge::testing::bonded_consolidation_sets();
  sets.push_back("Checkpoint/interval seconds=" + std::to_string(kCheckpointSeconds));
  std::string args = std::string(SANDBRIDGE_SOURCE_DIR) +
                     "/cases/dem-box-consolidation/dem-box-consolidation.prm --quiet";
  for (const auto& s : sets)
    args += " --set \"" + s + "\"";
  return args;
}

std::vector<std::string> split_arguments(const std::string& args) {
  // The case arguments as argv entries: words, with "..." groups kept whole.
  std::vector<std::string> out;
  std::string word;
  bool quoted = false;
  for (char c : args) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ' ' && !quoted) {
      if (!word.empty())
        out.push_back(word);
      word.clear();
    } else {
      word += c;
    }
  }
  if (!word.empty())
    out.push_back(word);
  return out;
}

class Resume : public sandbridge::testing::RunFolderTest {
 protected:
  void expect_rejected(const Result& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    for (const auto& f : fragments)
      EXPECT_NE(r.output.find(f), std::string::npos) << r.output;
  }
};

TEST_F(Resume, KilledRunResumesBitIdenticallyAndLosesAtMostOneInterval) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  auto t0 = std::chrono::steady_clock::now();
  const Result a = run_cli("run " + case_arguments() + " --output " + straight.string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const double straight_seconds = seconds_since(t0);

  // Start the same run, wait for its first checkpoint, let it go on for 1.5 intervals (so that
  // the kill falls between two checkpoints), then kill it.
  auto args = split_arguments("run " + case_arguments());
  args.push_back("--output");
  args.push_back(killed.string());
  t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_cli(args);
  ASSERT_GT(pid, 0);
  while (sandbridge::bridge::newest_checkpoint(killed).empty() && seconds_since(t0) < 60.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const double first_checkpoint_seconds = seconds_since(t0);
  ASSERT_FALSE(sandbridge::bridge::newest_checkpoint(killed).empty())
      << "no checkpoint within 60 s";
  std::this_thread::sleep_for(std::chrono::duration<double>(1.5 * kCheckpointSeconds));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended before it could be killed";
  ::kill(pid, SIGKILL);
  const auto kill_time = fs::file_time_type::clock::now();
  const double kill_seconds = seconds_since(t0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  EXPECT_FALSE(fs::exists(killed / "summary.json"));

  // What the kill lost: the wall-clock time since the newest complete checkpoint.
  const fs::path newest = sandbridge::bridge::newest_checkpoint(killed);
  const double lost_seconds =
      std::chrono::duration<double>(kill_time - fs::last_write_time(newest)).count();
  const long checkpoint_step = sandbridge::dem::read_checkpoint_header(newest).step;
  // One interval, plus the 100 steps between checks and the write itself (well below 0.1 s).
  EXPECT_LE(lost_seconds, kCheckpointSeconds + 0.1);

  t0 = std::chrono::steady_clock::now();
  const Result b = run_cli("run --resume " + killed.string() + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const double resume_seconds = seconds_since(t0);
  std::printf(
      "uninterrupted run %.2f s; killed run: first checkpoint after %.2f s, killed after %.2f s, "
      "%.3f s after its newest checkpoint (step %ld); resumed run %.2f s\n",
      straight_seconds, first_checkpoint_seconds, kill_seconds, lost_seconds, checkpoint_step,
      resume_seconds);

  const auto sa = nlohmann::json::parse(slurp(straight / "summary.json"));
  const auto sb = nlohmann::json::parse(slurp(killed / "summary.json"));
  EXPECT_EQ(sa["results"], sb["results"]) << sa["results"].dump(1) << "\n" << sb["results"].dump(1);
  EXPECT_EQ(sb["resumed_from"], newest.string());
  EXPECT_GT(sa["results"]["bonds_broken"].get<long>(), 0);  // the hold broke some bonds
  EXPECT_EQ(slurp(straight / "consolidation_history.csv"),
            slurp(killed / "consolidation_history.csv"));
  EXPECT_EQ(slurp(straight / "particles" / "particles.xdmf"),
            slurp(killed / "particles" / "particles.xdmf"));
  // The final particle snapshot, bit for bit.
  std::string last;
  for (const auto& e : fs::directory_iterator(straight / "particles"))
    if (e.path().extension() == ".h5" && e.path().filename().string() > last)
      last = e.path().filename().string();
  for (const char* field : {"position", "velocity", "spin"}) {
    const auto pa = sandbridge::dem::read_snapshot_dataset(straight / "particles" / last, field);
    const auto pb = sandbridge::dem::read_snapshot_dataset(killed / "particles" / last, field);
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)), 0) << field;
  }
  EXPECT_TRUE(fs::exists(killed / "log.txt"));
  EXPECT_NE(slurp(killed / "log.txt").find("resumed from"), std::string::npos);

  // A finished run has nothing to resume.
  expect_rejected(run_cli("run --resume " + killed.string()), {"finished", "nothing to resume"});
}

// SIGTERM once the run checkpoints: a final checkpoint is written at the next point where the
// run would checkpoint, the log and summary.json say so ("interrupted"), the exit code is
// 128 + 15, and the run resumes from there to the end. Without checkpoints, SIGTERM stops the run
// at once with a message.
TEST_F(Resume, SigtermWritesAFinalCheckpointAndTheRunResumes) {
  const fs::path stopped = dir_ / "stopped";
  std::vector<std::string> argv = {"run"};
  for (const auto& a : split_arguments(case_arguments() + " --output " + stopped.string()))
    argv.push_back(a);
  const pid_t pid = start_cli(argv);
  ASSERT_GT(pid, 0);
  const auto t0 = std::chrono::steady_clock::now();
  while (sandbridge::bridge::newest_checkpoint(stopped).empty() && seconds_since(t0) < 60.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_FALSE(sandbridge::bridge::newest_checkpoint(stopped).empty());
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  std::ifstream in(stopped / "summary.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["status"], "interrupted");
  const std::string message = summary["error"].get<std::string>();
  EXPECT_NE(message.find("stopped by SIGTERM; final checkpoint"), std::string::npos) << message;
  const fs::path final_checkpoint = sandbridge::bridge::newest_checkpoint(stopped);
  EXPECT_NE(message.find(final_checkpoint.filename().string()), std::string::npos) << message;

  const Result resumed = run_cli("run --resume " + stopped.string() + " --quiet");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  std::ifstream done(stopped / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(done)["status"], "completed");

  // No checkpoints: stopped at once, with a message.
  const pid_t bare = start_cli({"run",
                                std::string(SANDBRIDGE_SOURCE_DIR) +
                                    "/cases/dem-box-consolidation/dem-box-consolidation.prm",
                                "--quiet", "--output", (dir_ / "bare").string()});
  // The handlers are installed right after the log is opened; the run lasts about 2 s.
  const auto t1 = std::chrono::steady_clock::now();
  while (!fs::exists(dir_ / "bare" / "log.txt.partial") && seconds_since(t1) < 30.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ::kill(bare, SIGTERM);
  ASSERT_EQ(::waitpid(bare, &status, 0), bare);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_FALSE(fs::exists(dir_ / "bare" / "summary.json"));
}

TEST_F(Resume, RefusedWithoutCheckpointWithChangedParametersOrAnotherVersion) {
  const fs::path run = dir_ / "run";
  const Result a = run_cli("run " + case_arguments() + " --output " + run.string() +
                           " --set \"Checkpoint/interval steps=3000\"");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string parameters = slurp(run / "parameters.prm");
  const fs::path checkpoint = sandbridge::bridge::newest_checkpoint(run);
  ASSERT_FALSE(checkpoint.empty());

  // A run folder as a killed run leaves it: no summary.json.
  const auto interrupted = [&](const std::string& name) {
    const fs::path d = dir_ / name;
    fs::create_directories(d / "checkpoints");
    std::ofstream(d / "parameters.prm") << parameters;
    return d;
  };
  const fs::path none = interrupted("none");
  expect_rejected(run_cli("run --resume " + none.string()), {"no checkpoint in"});

  const fs::path changed = interrupted("changed");
  fs::copy_file(checkpoint, changed / "checkpoints" / checkpoint.filename());
  std::string edited = parameters;
  const std::string key = "set friction";
  edited.insert(edited.find("=", edited.find(key)) + 1, " 0.25 #");
  std::ofstream(changed / "parameters.prm") << edited;
  expect_rejected(run_cli("run --resume " + changed.string()),
                  {"differs from the parameters the checkpoint was written with", "0.25"});

  const fs::path old = interrupted("old");
  sandbridge::dem::CheckpointHeader header = sandbridge::dem::read_checkpoint_header(checkpoint);
  header.program_version = "0.0.1";
  sandbridge::dem::write_checkpoint(old / "checkpoints" / checkpoint.filename(), header, {});
  expect_rejected(run_cli("run --resume " + old.string()),
                  {"written by sandbridge 0.0.1", "cannot continue it"});

  const fs::path format = interrupted("format");
  header.format_version = sandbridge::dem::checkpoint_format_version + 1;
  sandbridge::dem::write_checkpoint(format / "checkpoints" / checkpoint.filename(), header, {});
  expect_rejected(run_cli("run --resume " + format.string()), {"format version"});

  expect_rejected(run_cli("run --resume " + (dir_ / "missing").string()), {"is not a folder"});
  expect_rejected(run_cli("run --resume " + run.string() + " --set \"Hold/steps=1\""),
                  {"cannot be given with it"});
}

}  // namespace
