// `sandbridge run --resume` on the sdp-triaxial-undrained scene. The small Syncrude case
// (656 grains, 500 DEM steps per increment) with increments of 0.2 % instead of 0.05 % (60 to
// 12 %, the pore pressure negative from about 7 %) runs once without checkpoints; the same case
// with a checkpoint every 5000 loading steps (ten increments) is killed with SIGKILL just after
// the checkpoint of the prepared sample, resumed (the preparation is not repeated), killed again
// after a checkpoint where the water stiffness is negative, and resumed to the end. Its
// triaxial.csv and summary numbers must equal those of the uninterrupted run bit for bit (same
// thread count): the undrained calibration, the water elements, the sign of their stiffness and
// the E_w update of Eq. 4.53-4.57 all continue exactly. The drained test (Table 5.1 stresses),
// killed once inside its loading, likewise. And the refusals: a checkpoint whose scene section is
// another scene's, or this scene's with the other drainage, is refused with the mismatch named.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridge/run/checkpointer.h"
#include "cli_runner.h"
#include "kill_and_resume.h"

namespace fs = std::filesystem;

namespace {

using namespace sandbridge::testing;  // the kill-and-resume steps
using Result = CliResult;

constexpr long kStepsPerIncrement = 500;                    // the small case's
constexpr double kStrainIncrement = 0.002;                  // 4 x the case's 0.05 %
constexpr int kIncrements = 60;                             // to the case's 12 %
constexpr long kCheckpointSteps = 10 * kStepsPerIncrement;  // every ten increments
// The second kill falls after the checkpoint past this step: increment 39 (7.8 %) or later,
// where u and the water stiffness are negative.
constexpr long kSecondKillAfter = 15000;

std::vector<std::string> case_arguments(bool checkpoints, std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), "SDP triaxial/strain increment=" + std::to_string(kStrainIncrement));
  if (checkpoints)
    sets.push_back("Checkpoint/interval steps=" + std::to_string(kCheckpointSteps));
  return run_case_arguments("sdp-triaxial-syncrude/sdp-triaxial-syncrude-small.prm", sets);
}

// The drained calibration test of Table 5.1 on the same small sample.
std::vector<std::string> drained_arguments(bool checkpoints) {
  return case_arguments(checkpoints,
                        {"SDP triaxial/drainage=drained", "SDP triaxial/vertical stress=5.4e5",
                         "SDP triaxial/horizontal stress=2.7e5"});
}

// triaxial.csv and the summary numbers (it holds no timings), bit for bit.
void expect_same_outputs(const fs::path& straight, const fs::path& killed) {
  const nlohmann::json ra = summary_results(straight), rb = summary_results(killed);
  EXPECT_EQ(ra, rb) << ra.dump(1) << "\n" << rb.dump(1);
  const std::string table = slurp(straight / "triaxial.csv");
  EXPECT_EQ(table, slurp(killed / "triaxial.csv"));
  // One row per increment and the consolidated state, under a header.
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), kIncrements + 2);
}

// The signed virtual water modulus of triaxial.csv after increment k (its last column but one).
double modulus_after(const fs::path& run, int k) {
  std::istringstream in(slurp(run / "triaxial.csv"));
  std::string line;
  for (int row = 0; row <= k + 1; ++row)
    std::getline(in, line);
  std::vector<std::string> cells;
  std::istringstream cut(line);
  for (std::string cell; std::getline(cut, cell, ',');)
    cells.push_back(cell);
  return cells.size() >= 2 ? std::stod(cells[cells.size() - 2]) : 0.0;
}

class TriaxialResume : public RunFolderTest {};

TEST_F(TriaxialResume, UndrainedKilledTwiceResumesBitIdentically) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  double straight_seconds = 0.0;
  ASSERT_NO_FATAL_FAILURE(run_uninterrupted(case_arguments(false), straight, straight_seconds));

  // Killed just after the checkpoint of the prepared sample (step 0), resumed from it, killed
  // again after a checkpoint inside the loading, resumed from that one to the end.
  const TwoKills kills = kill_twice(case_arguments(true), killed, kSecondKillAfter);
  const long second = kills.second;
  EXPECT_EQ(kills.first, 0) << "the first kill should fall before the second checkpoint";
  EXPECT_GT(second, kSecondKillAfter);
  // The loading steps count the solid-only trial increment: (increments + 1) x 500 in all.
  EXPECT_LT(second, (kIncrements + 1) * kStepsPerIncrement);
  EXPECT_EQ(second % kCheckpointSteps, 0);
  // The killed run left its history up to that checkpoint: the straight run's first rows.
  const int done_at_kill = static_cast<int>(second / kStepsPerIncrement) - 1;
  const std::string partial = slurp(killed / "triaxial.csv");
  const std::string full = slurp(straight / "triaxial.csv");
  EXPECT_EQ(std::count(partial.begin(), partial.end(), '\n'), done_at_kill + 2);
  EXPECT_EQ(full.compare(0, partial.size(), partial), 0) << "not a prefix of the straight run's";
  const auto t0 = std::chrono::steady_clock::now();
  const Result b = resume(killed);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  print_kill_and_resume_times(straight_seconds, kills, seconds_since(t0));
  const std::string log = slurp(killed / "log.txt");
  EXPECT_NE(log.find("at step " + std::to_string(second) + "\n"), std::string::npos) << log;
  const int increments_done = static_cast<int>(second / kStepsPerIncrement) - 1;
  EXPECT_NE(log.find("continuing the loading after " + std::to_string(increments_done) + " of " +
                     std::to_string(kIncrements) + " increments"),
            std::string::npos)
      << log;

  expect_same_outputs(straight, killed);
  // The resumed run continued with a negative water stiffness (the sign is restored).
  EXPECT_LT(modulus_after(straight, increments_done), 0.0);
  const nlohmann::json r = summary_results(straight);
  EXPECT_EQ(r["drainage"], "undrained");
  EXPECT_GT(r["calibrated_virtual_water_modulus_Pa"].get<double>(), 0.0);
  EXPECT_GT(r["max_pore_pressure_Pa"].get<double>(), 0.0);  // the water elements are exercised
  // Dilation after the peak (the negative stiffness) lowers the pressure again; whether it goes
  // below zero within these few increments depends on the realization (it does with the scalar
  // pair loop, not with the eight-lane one), so only the fall is asserted.
  EXPECT_LT(r["final_pore_pressure_Pa"].get<double>(), r["max_pore_pressure_Pa"].get<double>());
}

TEST_F(TriaxialResume, DrainedKilledInsideTheLoadingResumesBitIdentically) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  double straight_seconds = 0.0;
  ASSERT_NO_FATAL_FAILURE(run_uninterrupted(drained_arguments(false), straight, straight_seconds));
  auto args = drained_arguments(true);
  args.insert(args.end(), {"--output", killed.string()});
  const long step = kill_after_checkpoint(args, killed, 0);
  EXPECT_GT(step, 0);
  EXPECT_LT(step, kIncrements * kStepsPerIncrement);
  const Result b = resume(killed);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  std::printf("drained test killed at the checkpoint of step %ld\n", step);
  expect_same_outputs(straight, killed);
  EXPECT_EQ(summary_results(straight)["drainage"], "drained");
}

// What another scene, or this one with the other drainage, leaves in a checkpoint.
struct ForeignScene : ForgedScene {
  std::string scene_name;  ///< empty: none written
  std::string drainage;    ///< empty: none written
  void save_checkpoint(sandbridge::dem::SectionWriter& out) const override {
    if (!scene_name.empty())
      out.write_text("scene name", scene_name);
    if (!drainage.empty())
      out.write_text("drainage", drainage);
    out.write_real("loading seconds", 0.0);
  }
};

ForeignScene foreign(std::string scene_name, std::string drainage = "") {
  ForeignScene s;
  s.scene_name = std::move(scene_name);
  s.drainage = std::move(drainage);
  return s;
}

TEST_F(TriaxialResume, RefusesACheckpointOfAnotherSceneOrDrainageNamingTheMismatch) {
  // Two increments with a checkpoint after each: a real header (versions, parameters) to forge
  // from.
  const fs::path run = dir_ / "run";
  const Result a = run_into(
      case_arguments(false, {"Checkpoint/interval steps=1", "SDP triaxial/max axial strain=0.004"}),
      run);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const fs::path checkpoint = sandbridge::bridge::newest_checkpoint(run);
  ASSERT_FALSE(checkpoint.empty());
  const auto refused = [&](const std::string& name, const ForeignScene& scene,
                           const std::vector<std::string>& fragments) {
    expect_forged_checkpoint_refused(dir_ / name, checkpoint, scene, fragments);
  };
  refused("unnamed", foreign(""),
          {"written by another scene", "this case runs scene 'sdp-triaxial-undrained'"});
  refused("sanding", foreign("spf-sanding"),
          {"written by scene 'spf-sanding'", "cannot continue it"});
  refused("drained", foreign("sdp-triaxial-undrained", "drained"),
          {"the checkpoint's test is drained, this case's undrained", "SDP triaxial/drainage"});
}

}  // namespace
