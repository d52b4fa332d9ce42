// Run infrastructure: atomic files, CSV, timing table, progress line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bridge/run/atomic_file.h"
#include "bridge/run/phase_timer.h"
#include "bridge/run/progress.h"
#include "bridge/run/run_context.h"

using namespace sandbridge::bridge;
namespace fs = std::filesystem;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("sandbridge-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(AtomicFile, WritesWholeContentAndLeavesNoTemporary) {
  const auto dir = fresh_dir("atomic");
  write_file_atomically(dir / "a.txt", "first");
  write_file_atomically(dir / "a.txt", "second, longer");
  EXPECT_EQ(slurp(dir / "a.txt"), "second, longer");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  EXPECT_THROW(write_file_atomically(dir / "missing" / "b.txt", "x"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(CsvTable, HeaderThenRowsAndRowWidthChecked) {
  CsvTable t;
  t.columns = {"r [m]", "p [Pa]"};
  t.rows = {{0.008, 1e6}, {0.08, 2.5e-3}};
  EXPECT_EQ(t.to_string(), "r [m],p [Pa]\n0.008,1000000\n0.08,0.0025\n");
  t.rows.push_back({1.0});
  EXPECT_THROW(t.to_string(), std::logic_error);
}

TEST(PhaseTimer, AccumulatesCallsAndSeconds) {
  PhaseTimer timer;
  timer.add("flow", 0.5);
  timer.add("contacts", 0.25);
  timer.add("flow", 1.0);
  const auto rows = timer.rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].phase, "flow");
  EXPECT_EQ(rows[0].calls, 2);
  EXPECT_DOUBLE_EQ(rows[0].seconds, 1.5);
  EXPECT_NE(timer.table(2.0).find("75.0%"), std::string::npos);
}

TEST(Progress, FormatsPercentRateAndEta) {
  // 250 of 1000 steps in 5 s: 50 steps/s, 750 left, 15 s to go.
  EXPECT_EQ(Progress::format(250, 1000, 5.0, "steps"), " 25.0%  50 steps/s  ETA 0:15");
}

TEST(RunContext, FinishWritesSummaryAndMovesLogIntoPlace) {
  const auto dir = fresh_dir("context");
  {
    RunContext context(dir / "out", true);
    context.log("hello");
    EXPECT_TRUE(fs::exists(dir / "out" / "log.txt.partial"));
    context.results()["answer"] = 42;
    context.finish({{"case", "test"}});
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "log.txt.partial"));
  EXPECT_NE(slurp(dir / "out" / "log.txt").find("hello"), std::string::npos);
  const auto summary = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["results"]["answer"], 42);
  EXPECT_EQ(summary["case"], "test");
  EXPECT_TRUE(summary.contains("wall_time_seconds"));
  fs::remove_all(dir);
}

TEST(RunContext, AnUnfinishedRunLeavesOnlyAPartialLog) {
  const auto dir = fresh_dir("unfinished");
  { RunContext context(dir / "out", true); }
  EXPECT_TRUE(fs::exists(dir / "out" / "log.txt.partial"));
  EXPECT_FALSE(fs::exists(dir / "out" / "log.txt"));
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  fs::remove_all(dir);
}
