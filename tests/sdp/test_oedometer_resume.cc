// `sandbridge run --resume` on the sdp-oedometer scene with the prescribed Terzaghi targets. The
// loose packing at its ctest size (3 x 3 x 5 spheres, the case's ten time factors) runs once
// without checkpoints; the same case with a checkpoint after every time factor is killed with
// SIGKILL just after the checkpoint of the prepared sample (seated, drained increment,
// calibration, undrained load), resumed (the preparation is not repeated), killed again after a
// checkpoint inside the dissipation, and resumed to the end. Its oedometer.csv and summary
// numbers must equal those of the uninterrupted run bit for bit: the water elements, the
// drainage layers and the results so far all continue exactly. And the refusals: a checkpoint
// whose scene section is another scene's is refused with the scene named, and checkpoints of
// the Darcy-grid targets are refused naming the parameter.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bridge/run/checkpointer.h"
#include "cli_runner.h"
#include "dem/io/checkpoint_file.h"
#include "kill_and_resume.h"

namespace fs = std::filesystem;

namespace {

using sandbridge::testing::kill_after_checkpoint;
using sandbridge::testing::run_cli;
using sandbridge::testing::seconds_since;
using sandbridge::testing::shell_words;
using sandbridge::testing::slurp;
using Result = sandbridge::testing::CliResult;

constexpr int kTimeFactors = 10;  // the case's, after T_v = 0

std::vector<std::string> case_arguments(std::vector<std::string> sets = {}) {
  std::vector<std::string> args = {
      "run", std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/sdp-oedometer/sdp-oedometer.prm",
      "--quiet"};
  sets.insert(sets.begin(), {"Oedometer/spheres along x=3", "Oedometer/spheres along y=3"});
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  return args;
}

const char* const kEveryTimeFactor = "Checkpoint/interval steps=1";

nlohmann::json numbers_of(const fs::path& run) {
  return nlohmann::json::parse(slurp(run / "summary.json"))["results"];
}

class OedometerResume : public sandbridge::testing::RunFolderTest {};

TEST_F(OedometerResume, KilledTwiceResumesBitIdentically) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  auto t0 = std::chrono::steady_clock::now();
  const Result a = run_cli(shell_words(case_arguments()) + " --output " + straight.string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const double straight_seconds = seconds_since(t0);
  EXPECT_FALSE(fs::exists(straight / "checkpoints"));  // off by default

  auto args = case_arguments({kEveryTimeFactor});
  args.insert(args.end(), {"--output", killed.string()});
  const long first = kill_after_checkpoint(args, killed, -1);
  EXPECT_GT(first, 0);  // the preparation's DEM steps
  const long second =
      kill_after_checkpoint({"run", "--resume", killed.string(), "--quiet"}, killed, first);
  EXPECT_GT(second, first);
  t0 = std::chrono::steady_clock::now();
  const Result b = run_cli("run --resume " + killed.string() + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  std::printf(
      "uninterrupted run %.2f s; killed at checkpoints of steps %ld and %ld; the last "
      "resumed run %.2f s\n",
      straight_seconds, first, second, seconds_since(t0));
  const std::string log = slurp(killed / "log.txt");
  EXPECT_NE(log.find("at step " + std::to_string(second) + "\n"), std::string::npos) << log;

  const nlohmann::json ra = numbers_of(straight), rb = numbers_of(killed);
  EXPECT_EQ(ra, rb) << ra.dump(1) << "\n" << rb.dump(1);
  const std::string table = slurp(straight / "oedometer.csv");
  EXPECT_EQ(table, slurp(killed / "oedometer.csv"));
  // One row per time factor and T_v = 0, under a header.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), kTimeFactors + 2);
  EXPECT_TRUE(ra["converged"].get<bool>());
}

// A scene section written to order, standing in for what another scene leaves in a checkpoint.
struct ForeignScene : sandbridge::dem::Checkpointable {
  std::string scene_name;
  std::string checkpoint_section() const override { return "scene"; }
  void save_checkpoint(sandbridge::dem::SectionWriter& out) const override {
    out.write_text("scene name", scene_name);
  }
  void load_checkpoint(const sandbridge::dem::SectionReader&) override {}
};

TEST_F(OedometerResume, RefusesAnotherScenesCheckpointAndTheDarcyGrid) {
  // One time factor with a checkpoint after it: a real header to forge from.
  const fs::path run = dir_ / "run";
  const Result a =
      run_cli(shell_words(case_arguments({kEveryTimeFactor, "Oedometer/time factors=0.1"})) +
              " --output " + run.string());
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const fs::path checkpoint = sandbridge::bridge::newest_checkpoint(run);
  ASSERT_FALSE(checkpoint.empty());
  const sandbridge::dem::CheckpointHeader header =
      sandbridge::dem::read_checkpoint_header(checkpoint);

  ForeignScene triaxial;
  triaxial.scene_name = "sdp-triaxial-undrained";
  const fs::path d = dir_ / "foreign";
  fs::create_directories(d / "checkpoints");
  std::ofstream(d / "parameters.prm") << header.parameters;
  sandbridge::dem::write_checkpoint(d / "checkpoints" / checkpoint.filename(), header, {&triaxial});
  const Result r = run_cli("run --resume " + d.string() + " --quiet");
  EXPECT_NE(r.exit_code, 0) << r.output;
  for (const std::string f : {"written by scene 'sdp-triaxial-undrained'",
                              "this case runs scene 'sdp-oedometer'", "cannot continue it"})
    EXPECT_NE(r.output.find(f), std::string::npos) << r.output;

  const Result darcy = run_cli(
      shell_words(case_arguments({kEveryTimeFactor, "Oedometer/dissipation targets=darcy grid"})) +
      " --output " + (dir_ / "darcy").string());
  EXPECT_NE(darcy.exit_code, 0) << darcy.output;
  EXPECT_NE(darcy.output.find("Oedometer/dissipation targets"), std::string::npos) << darcy.output;
  EXPECT_NE(darcy.output.find("darcy grid"), std::string::npos) << darcy.output;
}

}  // namespace
