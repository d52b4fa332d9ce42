// `sandbridge run --resume` on the spf-sanding scene. A cut-down thick-walled cylinder (about 900
// grains, six coupling iterations of 500 DEM steps, grains produced into the well) runs once
// without checkpoints; the same case with a checkpoint every two iterations is killed with
// SIGKILL just after its dry-state checkpoint, resumed, killed again after a checkpoint inside the
// coupling, and resumed to the end. Its results must equal those of the uninterrupted run bit for
// bit (same thread count): produced sand, particles left, the iteration table but for its
// wall-clock columns, the stress and pressure profile, the production record and the final
// particle positions. The cut-down step-rate block is killed once inside its loading schedule and
// must end its steps at the same times with the same sand. And the refusals: a checkpoint whose
// scene section is another scene's, or of a case with another layout, is refused with the mismatch
// named.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridge/run/checkpointer.h"
#include "cli_runner.h"
#include "dem/io/particle_snapshot.h"
#include "kill_and_resume.h"

namespace fs = std::filesystem;

namespace {

using namespace sandbridge::testing;  // the kill-and-resume steps
using Result = CliResult;

constexpr long kStepsPerIteration = 500;
constexpr int kIterations = 6;
constexpr long kCheckpointSteps = 2 * kStepsPerIteration;  // every two coupling iterations

std::vector<std::string> with_sets(const std::string& case_file, std::vector<std::string> sets,
                                   bool checkpoints) {
  sets.insert(sets.end(),
              {"Packing/radius min=0.0008", "Packing/max equilibrium steps=5000",
               "Equilibrium/max steps=3000",
               "SPF/Coupling cycle/DEM steps per iteration=" + std::to_string(kStepsPerIteration)});
  if (checkpoints)
    sets.push_back("Checkpoint/interval steps=" + std::to_string(kCheckpointSteps));
  return run_case_arguments(case_file, sets);
}

// twc-risnes-small cut down to seconds: coarser grains (0.8-1.3 mm, ~900), capped equilibria,
// 2 MPa far field and 0.5 MPa fluid pressure, six iterations that never count as converged.
std::vector<std::string> case_arguments(bool checkpoints) {
  return with_sets("twc-risnes/twc-risnes-small.prm",
                   {"Sanding test/Sigma H=2e6", "Sanding test/Sigma h=2e6",
                    "Sanding test/axial stress=2e6", "SPF/Darcy flow/outer pressure=0.5e6",
                    "SPF/Coupling cycle/maximum iterations=" + std::to_string(kIterations),
                    "SPF/Coupling cycle/tolerance=1e-9"},
                   checkpoints);
}

// block-sanding-small-step-rate cut down likewise (~1,200 grains, one thread, an 8-block ring),
// its schedule to three steps of 0.4 ms (about four iterations each) with a short rate window,
// so that steps end by duration and by steadiness.
std::vector<std::string> schedule_arguments(bool checkpoints) {
  return with_sets("block-sanding/block-sanding-small-step-rate.prm",
                   {"Sanding test/threads=1", "SPF/Flow grid/blocks theta=8",
                    "Loading schedule/steps=3e6 3e6 0.5e6 0.0004; 4e6 4e6 1e6 0.0004; "
                    "5e6 5e6 1.5e6 0.0004",
                    "Loading schedule/minimum hold=0.0002", "Loading schedule/rate window=0.0001"},
                   checkpoints);
}

// Summary results without the wall-clock timings, which no two runs share.
nlohmann::json numbers_of(const fs::path& run) {
  nlohmann::json r = summary_results(run);
  for (const char* timing : {"flow_seconds", "dem_seconds", "flow_solve_fraction"})
    r["flow"].erase(timing);
  return r;
}

// spf_iterations.csv without its wall-clock columns (flow solve, DEM steps, update [s]).
std::string iteration_numbers(const fs::path& run) {
  std::istringstream in(slurp(run / "spf_iterations.csv"));
  std::string line, out;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string cell;
    for (int column = 0; std::getline(cells, cell, ','); ++column)
      if (column < 5 || column > 7)
        out += cell + ",";
    out += "\n";
  }
  return out;
}

std::string last_snapshot(const fs::path& run) {
  std::string last;
  for (const auto& e : fs::directory_iterator(run / "particles"))
    if (e.path().extension() == ".h5" && e.path().filename().string() > last)
      last = e.path().filename().string();
  return last;
}

// Everything but the wall-clock times, bit for bit: summary numbers, tables, final particles.
void expect_same_outputs(const fs::path& straight, const fs::path& killed) {
  const nlohmann::json ra = numbers_of(straight), rb = numbers_of(killed);
  EXPECT_EQ(ra, rb) << ra.dump(1) << "\n" << rb.dump(1);
  EXPECT_EQ(iteration_numbers(straight), iteration_numbers(killed));
  for (const char* table :
       {"sand_production.csv", "produced_clusters.csv", "profile_flow.csv", "profile_dry.csv",
        "breakout_final_tension.csv", "breakout_final_shear.csv"})
    EXPECT_EQ(slurp(straight / table), slurp(killed / table)) << table;
  EXPECT_EQ(slurp(straight / "particles" / "particles.xdmf"),
            slurp(killed / "particles" / "particles.xdmf"));
  const std::string last = last_snapshot(straight);
  ASSERT_EQ(last, last_snapshot(killed));
  for (const char* field : {"position", "velocity"}) {
    const auto pa = sandbridge::dem::read_snapshot_dataset(straight / "particles" / last, field);
    const auto pb = sandbridge::dem::read_snapshot_dataset(killed / "particles" / last, field);
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(double)), 0) << field;
  }
}

class SandingResume : public RunFolderTest {};

TEST_F(SandingResume, KilledTwiceResumesBitIdentically) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  double straight_seconds = 0.0;
  ASSERT_NO_FATAL_FAILURE(run_uninterrupted(case_arguments(false), straight, straight_seconds));

  // Killed just after the dry-state checkpoint (step 0), resumed from it, killed again after a
  // checkpoint inside the coupling, resumed from that one to the end.
  const TwoKills kills = kill_twice(case_arguments(true), killed);
  const long second = kills.second;
  EXPECT_EQ(kills.first, 0) << "the first kill should fall before the second checkpoint";
  EXPECT_GT(second, kills.first);
  EXPECT_LT(second, kIterations * kStepsPerIteration);
  EXPECT_EQ(second % kCheckpointSteps, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const Result b = resume(killed);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  print_kill_and_resume_times(straight_seconds, kills, seconds_since(t0));
  const std::string log = slurp(killed / "log.txt");
  EXPECT_NE(log.find("at step 0\n"), std::string::npos) << log;
  EXPECT_NE(log.find("at step " + std::to_string(second) + "\n"), std::string::npos) << log;

  expect_same_outputs(straight, killed);
  const nlohmann::json r = numbers_of(straight);
  EXPECT_GT(r["produced_grains"].get<long>(), 0);  // the production record is exercised
  EXPECT_EQ(r["flow"]["iterations"].get<int>(), kIterations);
}

// The step-rate block killed once inside its schedule: the steps end at the same times with the
// same produced sand, and everything else as above.
TEST_F(SandingResume, StepRateScheduleKilledInsideAStepResumesBitIdentically) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed";
  double straight_seconds = 0.0;
  ASSERT_NO_FATAL_FAILURE(run_uninterrupted(schedule_arguments(false), straight, straight_seconds));
  auto args = schedule_arguments(true);
  args.insert(args.end(), {"--output", killed.string()});
  const long step = kill_after_checkpoint(args, killed, 0);
  EXPECT_GT(step, 0);
  const Result b = resume(killed);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  std::printf("step-rate block killed at the checkpoint of step %ld\n", step);
  expect_same_outputs(straight, killed);
  const nlohmann::json r = numbers_of(straight);
  ASSERT_EQ(r["schedule"].size(), 3u);
  bool steady = false, duration = false;
  for (const auto& o : r["schedule"]) {
    steady = steady || o["ended"] == "steady";
    duration = duration || o["ended"] == "duration";
  }
  EXPECT_TRUE(steady && duration) << r["schedule"].dump(1);
}

// What another scene or another layout of this one leaves in a checkpoint.
struct ForeignScene : ForgedScene {
  std::string scene_name;            ///< empty: none written (the consolidation scene writes none)
  std::vector<std::int64_t> layout;  ///< schedule, vessel shape, iteration columns
  void save_checkpoint(sandbridge::dem::SectionWriter& out) const override {
    if (!scene_name.empty())
      out.write_text("scene name", scene_name);
    if (!layout.empty())
      out.write_integers("layout", layout);
    out.write_integers("counters", {0, 0, 0});
  }
};

ForeignScene foreign(std::string scene_name, std::vector<std::int64_t> layout = {}) {
  ForeignScene s;
  s.scene_name = std::move(scene_name);
  s.layout = std::move(layout);
  return s;
}

TEST_F(SandingResume, RefusesACheckpointOfAnotherSceneOrLayoutNamingTheMismatch) {
  // One iteration with checkpoints: a real header (versions, parameters) to forge from.
  const fs::path run = dir_ / "run";
  auto args = case_arguments(true);
  args.insert(args.end(), {"--set", "SPF/Coupling cycle/maximum iterations=1"});
  const Result a = run_into(args, run);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const fs::path checkpoint = sandbridge::bridge::newest_checkpoint(run);
  ASSERT_FALSE(checkpoint.empty());
  const auto refused = [&](const std::string& name, const ForeignScene& scene,
                           const std::vector<std::string>& fragments) {
    expect_forged_checkpoint_refused(dir_ / name, checkpoint, scene, fragments);
  };
  const std::int64_t cylinder = 1, columns = 10;
  refused("unnamed", foreign(""),
          {"written by another scene", "this case runs scene 'spf-sanding'"});
  refused("consolidation", foreign("dem-box-consolidation"),
          {"written by scene 'dem-box-consolidation'", "cannot continue it"});
  refused("schedule", foreign("spf-sanding", {1, cylinder, columns}),
          {"follows a loading schedule, this case has none", "Loading schedule/steps"});
  refused("block", foreign("spf-sanding", {0, 0, columns}),
          {"the checkpoint's sample is a box, this case's a cylinder", "Packing/vessel"});
}

}  // namespace
