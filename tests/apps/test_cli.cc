// The sandbridge command as a user meets it: every subcommand, the demo run, and each class of
// bad input (a clear message naming the parameter, the value and what is allowed; exit code 2;
// no stack trace).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include "cli_runner.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bridge/analytic/risnes.h"
#include "bridge/scenes/wellbore_parameters.h"

namespace fs = std::filesystem;

namespace {

using sandbridge::testing::run_cli;
using sandbridge::testing::slurp;
using Result = sandbridge::testing::CliResult;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sandbridge-cli-" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A case file: the demo case with one line replaced or appended.
  std::string write_case(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  std::string demo() const {
    return std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/risnes-analytic/risnes-analytic.prm";
  }
  // Expects a rejected input: exit code 2, every fragment in the message, no stack trace.
  void expect_rejected(const Result& r, const std::vector<std::string>& fragments) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    for (const auto& f : fragments)
      EXPECT_NE(r.output.find(f), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Stacktrace"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Aborted"), std::string::npos) << r.output;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(Cli, VersionAndHelpOnEverySubcommand) {
  const auto v = run_cli("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.output.find("sandbridge 0."), std::string::npos);
  for (const char* sub :
       {"run", "verify", "params", "bench", "bench dem", "bench fem", "calibrate"}) {
    const auto h = run_cli(std::string(sub) + " --help");
    EXPECT_EQ(h.exit_code, 0) << sub;
    EXPECT_NE(h.output.find("usage: sandbridge " + std::string(sub)), std::string::npos) << sub;
  }
  expect_rejected(run_cli("frobnicate"), {"unknown command 'frobnicate'"});
  expect_rejected(run_cli("run --frobnicate x.prm"), {"unknown option '--frobnicate'"});
}

// Loads that pass their range checks but overflow the solution: every result that is NaN or
// infinite fails the run (exit 1) and is named, and a comparison with a NaN is not an error of
// 0 %.
TEST_F(Cli, NonFiniteResultsFailTheRunAndAreNamed) {
  const fs::path out = dir_ / "overflow";
  const auto r = run_cli("run " + std::string(SANDBRIDGE_SOURCE_DIR) +
                         "/cases/fem-wellbore/fem-wellbore.prm --quiet --output " + out.string() +
                         " --set 'Loading/Sigma H=1e308' --set 'Loading/Sigma h=1e308'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("not finite"), std::string::npos) << r.output;
  std::ifstream in(out / "summary.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["status"], "failed");
  const std::string error = summary["error"].get<std::string>();
  EXPECT_NE(error.find("max_error_vs_elastic_closed_form_rel"), std::string::npos) << error;
  EXPECT_NE(error.find("flow_rate_m3_per_s"), std::string::npos) << error;
}

// Two runs into one folder: the second, even with --overwrite, is refused while the first holds
// the folder, naming its process id, and the first run ends with its own files intact.
TEST_F(Cli, ASecondRunIntoALiveRunsFolderIsRefused) {
  const fs::path out = dir_ / "shared";
  const std::string case_file =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  const pid_t first = sandbridge::testing::start_cli(
      {"run", case_file, "--quiet", "--output", out.string(), "--set", "Sanding test/flow=false"});
  ASSERT_GT(first, 0);
  // The first run holds the folder once its lock file names it.
  const auto t0 = std::chrono::steady_clock::now();
  std::string holder;
  while (holder.empty() && sandbridge::testing::seconds_since(t0) < 30.0) {
    std::ifstream in(out / ".lock");
    std::getline(in, holder);
    if (holder.empty())
      ::usleep(20000);
  }
  ASSERT_EQ(holder, std::to_string(first));
  const auto second = run_cli("run " + case_file + " --quiet --overwrite --output " + out.string() +
                              " --set 'Sanding test/flow=false'");
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_NE(second.output.find("in use by another sandbridge run (process " + holder + ")"),
            std::string::npos)
      << second.output;
  const auto resumed = run_cli("run --resume " + out.string() + " --quiet");
  EXPECT_EQ(resumed.exit_code, 2);
  EXPECT_NE(resumed.output.find("in use"), std::string::npos) << resumed.output;
  int status = 0;
  ASSERT_EQ(::waitpid(first, &status, 0), first);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(out / "summary.json");
  ASSERT_TRUE(in.good());
  EXPECT_EQ(nlohmann::json::parse(in)["status"], "completed");
  EXPECT_TRUE(fs::exists(out / "log.txt"));
  // Once it has ended, --overwrite may replace it.
  EXPECT_EQ(
      run_cli("run " + std::string(SANDBRIDGE_SOURCE_DIR) +
              "/cases/fem-wellbore/fem-wellbore.prm --quiet --overwrite --output " + out.string())
          .exit_code,
      0);
}

TEST_F(Cli, ParameterReferenceMatchesTheCommittedOne) {
  const auto r = run_cli("params");
  ASSERT_EQ(r.exit_code, 0);
  const std::string committed = slurp(std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/parameters.md");
  EXPECT_EQ(r.output, committed) << "cases/parameters.md is out of date: regenerate it with "
                                    "`sandbridge params > cases/parameters.md` and review the diff";
  // Each parameter row has type, default, units and meaning.
  EXPECT_NE(r.output.find("| Cohesion | [Double 0...MAX_DOUBLE (inclusive)] | `4.3e6` | Pa |"),
            std::string::npos);
}

TEST_F(Cli, DemoRunWritesEveryOutputWithTheRightResult) {
  const auto out = dir_ / "demo";
  const auto r = run_cli("run " + demo() + " --quiet --output " + out.string() +
                         " --set \"Risnes profile/Number of points=25\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"summary.json", "log.txt", "parameters.prm", "risnes_profile.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["scene"], "risnes-analytic");
  // Typed values, and only the sections this scene reads.
  EXPECT_EQ(summary["parameters"]["Risnes profile"]["Number of points"], 25);
  EXPECT_EQ(summary["parameters"]["Loading"]["Outer pressure"].get<double>(), 10e6);
  EXPECT_FALSE(summary["parameters"].contains("Packing"));
  EXPECT_FALSE(summary["parameters"].contains("Far field"));
  EXPECT_TRUE(summary["host"].contains("hardware_threads"));
  EXPECT_EQ(summary["started_utc"].get<std::string>().size(), 20u);
  // The run must pass the case's parameters through: the closed form with P_0 = 10 MPa.
  sandbridge::bridge::RisnesInput in = sandbridge::bridge::WellboreParameters{}.risnes_input();
  in.outer_pressure = 10e6;
  const double Rc = sandbridge::bridge::RisnesSolution(in).plastic_radius();
  EXPECT_NEAR(summary["results"]["plastic_radius_m"].get<double>() / Rc, 1.0, 1e-12);
  // 25 points and a header line.
  const std::string csv = slurp(out / "risnes_profile.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 26);
  EXPECT_EQ(csv.rfind("r [m],", 0), 0u);

  // The same folder again is refused, then accepted with --overwrite.
  expect_rejected(run_cli("run " + demo() + " --quiet --output " + out.string()),
                  {"exists and is not empty", "--overwrite"});
  EXPECT_EQ(run_cli("run " + demo() + " --quiet --overwrite --output " + out.string()).exit_code,
            0);
}

TEST_F(Cli, JsonCaseFilesAreAccepted) {
  const auto path = write_case("case.json", R"({"Scene": "risnes-analytic",
    "Loading": {"Outer pressure": 0}, "Risnes profile": {"Number of points": 10}})");
  const auto out = dir_ / "json";
  const auto r = run_cli("run " + path + " --quiet --output " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  // No flow: the thesis's 2.6 mm plastic thickness on the Table 3.1 cylinder.
  EXPECT_NEAR(summary["results"]["plastic_thickness_m"].get<double>() * 1e3, 2.6, 0.08);
}

TEST_F(Cli, UnknownKeyIsRejectedWithTheNearestValidOne) {
  const auto path = write_case("typo.prm",
                               "set Scene = risnes-analytic\nsubsection Wellbore geometry\n"
                               "  set Inner radus = 0.01\nend\n");
  expect_rejected(run_cli("run " + path),
                  {"typo.prm:3", "unknown parameter 'Wellbore geometry/Inner radus'",
                   "did you mean 'Wellbore geometry/Inner radius'"});
  const auto section = write_case("section.prm", "subsection Wellbore geometri\nend\n");
  expect_rejected(run_cli("run " + section),
                  {"section.prm:1", "unknown subsection 'Wellbore geometri'",
                   "did you mean 'Wellbore geometry'"});
  expect_rejected(run_cli("run " + demo() + " --set \"Loading/Sigma hh=1\""),
                  {"unknown parameter 'Loading/Sigma hh'", "did you mean 'Loading/Sigma h"});
}

// The equilibrium controls and the SDP rigs' test friction live in Equilibrium and Contact only:
// a case still setting them in a rig's own section is refused, not silently ignored.
TEST_F(Cli, EquilibriumKeysOfARigsOwnSectionAreUnknown) {
  const auto path = write_case("moved.prm",
                               "set Scene = sdp-oedometer\nsubsection Oedometer\n"
                               "  set unbalanced force tolerance = 0.0001\nend\n");
  expect_rejected(run_cli("run " + path),
                  {"moved.prm:3", "unknown parameter 'Oedometer/unbalanced force tolerance'"});
  const std::string sanding =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  for (const char* key : {"Sanding test/max equilibrium steps=1000", "Walls/servo max velocity=0.2",
                          "Consolidation/stress tolerance=0.01", "Calibration/servo max velocity=1",
                          "SDP triaxial/friction=0.3", "Undrained compression/max steps=1000"}) {
    const std::string path_of_key = std::string(key).substr(0, std::string(key).find('='));
    expect_rejected(run_cli("run " + sanding + " --set \"" + key + "\""),
                    {"unknown parameter '" + path_of_key + "'"});
  }
  // Their one home is range-checked as any other key.
  expect_rejected(run_cli("run " + sanding + " --quiet --output " + (dir_ / "x").string() +
                          " --set \"Equilibrium/max steps=0\""),
                  {"parameter 'Equilibrium/max steps' = '0' is not allowed"});
}

TEST_F(Cli, ParseErrorNamesFileLineParameterValueAndAllowed) {
  const auto path = write_case("value.prm",
                               "set Scene = risnes-analytic\n\nsubsection Rock\n"
                               "  set Cohesion = four\nend\n");
  expect_rejected(run_cli("run " + path),
                  {"value.prm:4", "parameter 'Rock/Cohesion' = 'four'", "[Double 0...MAX_DOUBLE"});
  const auto syntax = write_case("syntax.prm", "set Scene = risnes-analytic\nsubsection Rock\n");
  expect_rejected(run_cli("run " + syntax), {"subsection 'Rock' is not closed"});
  expect_rejected(run_cli("run " + (dir_ / "missing.prm").string()), {"cannot open case file"});
}

TEST_F(Cli, PhysicallyImpossibleValuesAreRejectedBeforeAnyWork) {
  const std::map<std::string, std::vector<std::string>> cases = {
      {"Wellbore geometry/Inner radius=-0.01",
       {"'Wellbore geometry/Inner radius' = '-0.01'", "[Double 0...MAX_DOUBLE"}},
      {"Wellbore geometry/Outer radius=0.005",
       {"'Wellbore geometry/Outer radius' = '0.005'", "larger than the inner radius"}},
      {"Rock/Poisson ratio=0.5", {"'Rock/Poisson ratio' = '0.5'", "nu <= 0.49"}},
      // Accepted before, and 124,266 % off the closed form: the displacement formulation locks.
      {"Rock/Poisson ratio=0.4999999", {"'Rock/Poisson ratio' = '0.4999999'", "locks"}},
      {"Rock/Porosity=1", {"'Rock/Porosity' = '1'", "0 < porosity < 1"}},
      {"Fluid/viscosity=0", {"'Fluid/viscosity' = '0'", "mu > 0"}},
      {"Loading/Sigma H=30e6", {"'Loading/Sigma H' = '30000000'", "Sigma H >= Sigma h"}},
  };
  for (const auto& [assignment, fragments] : cases) {
    const auto out = dir_ / "never";
    expect_rejected(
        run_cli("run " + demo() + " --output " + out.string() + " --set \"" + assignment + "\""),
        fragments);
    EXPECT_FALSE(fs::exists(out)) << assignment << ": output written before the check";
  }
}

TEST_F(Cli, SampleChecksRunBeforeTheOutputFolderAndNameWhereTheValueWasSet) {
  const std::string box =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/dem-box-consolidation/dem-box-consolidation.prm";
  const auto out = dir_ / "never";
  // A time step above the smallest grain's own critical step: refused before the sample is
  // built, blamed on the override that set it.
  expect_rejected(
      run_cli("run " + box + " --output " + out.string() + " --set 'Integration/time step=1e-3'"),
      {"--set 'Integration/time step=1e-3': parameter 'Integration/time step' = '0.001'",
       "critical time step"});
  EXPECT_FALSE(fs::exists(out));
  // The same value in the file is blamed on its line.
  std::ifstream in(box);
  std::stringstream text;
  text << in.rdbuf();
  std::string prm = text.str();
  const auto at = prm.find("set time step = 0");
  ASSERT_NE(at, std::string::npos);
  prm.replace(at, std::string("set time step = 0").size(), "set time step = 1e-3");
  const int line = 1 + static_cast<int>(std::count(prm.begin(), prm.begin() + at, '\n'));
  const std::string file = write_case("box.prm", prm);
  expect_rejected(run_cli("run " + file + " --output " + out.string()),
                  {file + ":" + std::to_string(line) + ": parameter 'Integration/time step'"});
  EXPECT_FALSE(fs::exists(out));
  // Grains that no packing holds (took 44 s to refuse) and grains no memory holds (a box that
  // fits them): both at once, before any output.
  const auto start = std::chrono::steady_clock::now();
  expect_rejected(run_cli("run " + box + " --output " + out.string() +
                          " --set 'Sample/number of particles=1000000'"),
                  {"'Sample/number of particles' = '1000000'", "random close packing"});
  expect_rejected(
      run_cli("run " + box + " --output " + out.string() +
              " --set 'Sample/box size=3' --set 'Sample/number of particles=100000000'"),
      {"'Sample/number of particles' = '100000000'", "fits in memory", "GB"});
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
  EXPECT_FALSE(fs::exists(out));
  // A radius-expansion vessel of a billion grains names the size that makes it so.
  expect_rejected(run_cli("run " + std::string(SANDBRIDGE_SOURCE_DIR) +
                          "/cases/twc-risnes/twc-risnes-small.prm --output " + out.string() +
                          " --set 'Packing/outer radius=2' --set 'Packing/height=2'"),
                  {"--set 'Packing/outer radius=2'", "fits in memory"});
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, SceneMustBeNamedAndKnown) {
  const auto none = write_case("none.prm", "subsection Rock\n  set Cohesion = 1e6\nend\n");
  expect_rejected(run_cli("run " + none), {"parameter 'Scene' = ''", "risnes-analytic"});
  const auto typo = write_case("typo.prm", "set Scene = risnes-analytik\n");
  expect_rejected(run_cli("run " + typo), {"did you mean 'risnes-analytic'"});
}

TEST_F(Cli, VerifyPassesAndNamesUnknownCases) {
  const auto r = run_cli("verify risnes-thesis");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 passed, 0 failed"), std::string::npos) << r.output;
  expect_rejected(run_cli("verify risnes-thesys"), {"did you mean 'risnes-thesis'"});
}

TEST_F(Cli, BenchRecordsItsContactLoopAndRejectsAnUnknownOne) {
  const fs::path out = dir_ / "bench";
  expect_rejected(run_cli("bench dem --particles 200 --steps 2 --threads 1 --pair-loop fastest "
                          "--output " +
                          out.string()),
                  {"--pair-loop", "fastest", "vector or scalar"});
  for (const char* loop : {"scalar", "vector"}) {
    const auto r = run_cli("bench dem --particles 200 --steps 20 --threads 1 --pair-loop " +
                           std::string(loop) + " --output " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in(out / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(in);
    const std::string ran = s["pair_loop"].get<std::string>();
    // The vector loop runs where the build has it; otherwise the scalar one, and it says so.
    if (std::string(loop) == "scalar") {
      EXPECT_EQ(ran, "scalar");
    } else {
      EXPECT_TRUE(ran == "vector" || ran == "scalar") << ran;
    }
    EXPECT_EQ(s["n_steps"].get<long>(), 20);
    EXPECT_GT(s["particle_steps_per_second"].get<double>(), 0.0);
  }
}

// A byte-order mark, as editors on Windows write it, is no part of the first key.
TEST_F(Cli, AByteOrderMarkAtTheStartOfACaseFileIsSkipped) {
  const auto prm = write_case("bom.prm",
                              "\xEF\xBB\xBFset Scene = risnes-analytic\n"
                              "subsection Risnes profile\n  set Number of points = 7\nend\n");
  const auto json = write_case("bom.json",
                               "\xEF\xBB\xBF{\"Scene\": \"risnes-analytic\", \"Risnes profile\": "
                               "{\"Number of points\": 9}}");
  for (const auto& [path, points] : {std::pair{prm, 7}, std::pair{json, 9}}) {
    const auto out = dir_ / fs::path(path).extension().string().substr(1);
    const auto r = run_cli("run " + path + " --quiet --output " + out.string());
    ASSERT_EQ(r.exit_code, 0) << path << ": " << r.output;
    const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
    EXPECT_EQ(summary["scene"], "risnes-analytic") << path;
    EXPECT_EQ(summary["parameters"]["Risnes profile"]["Number of points"], points) << path;
  }
}

// One of two settings of a key would be ignored; which one is a guess the reader must not make.
TEST_F(Cli, AParameterSetTwiceInOneFileIsRefused) {
  const auto twice = write_case("twice.prm",
                                "set Scene = risnes-analytic\nsubsection Rock\n"
                                "  set Cohesion = 1e6\n\n  set Cohesion = 2e6\nend\n");
  expect_rejected(run_cli("run " + twice),
                  {"twice.prm:5", "parameter 'Rock/Cohesion' is set twice", "lines 3 and 5"});
  // The same subsection opened again is the same key.
  const auto reopened = write_case("reopened.prm",
                                   "set Scene = risnes-analytic\nsubsection Rock\n"
                                   "  set Cohesion = 1e6\nend\nsubsection Rock\n"
                                   "  set Cohesion = 2e6\nend\n");
  expect_rejected(run_cli("run " + reopened),
                  {"reopened.prm:6", "'Rock/Cohesion' is set twice", "lines 3 and 6"});
  const auto scenes = write_case("scenes.prm",
                                 "set Scene = risnes-analytic\n"
                                 "set Scene = fem-wellbore\n");
  expect_rejected(run_cli("run " + scenes),
                  {"scenes.prm:2", "parameter 'Scene' is set twice", "lines 1 and 2"});
  const auto json = write_case("twice.json", R"({"Scene": "risnes-analytic",
    "Rock": {"Cohesion": 1e6, "Cohesion": 2e6}})");
  expect_rejected(run_cli("run " + json), {"twice.json", "'Rock/Cohesion' is given twice"});
  // The same key name in two sections is two keys.
  const auto sections = write_case("sections.json", R"({"Scene": "risnes-analytic",
    "Rock": {"Friction angle": 46.5}, "Analytic reference": {"Friction angle": 46.5}})");
  EXPECT_EQ(
      run_cli("run " + sections + " --quiet --output " + (dir_ / "sections").string()).exit_code,
      0);
}

// A --set override of a key the file sets is what overrides are for.
TEST_F(Cli, AnOverrideOfAKeyTheFileSetsIsNotADuplicate) {
  const auto out = dir_ / "override";
  const auto r = run_cli("run " + demo() + " --quiet --output " + out.string() +
                         " --set \"Risnes profile/Number of points=11\""
                         " --set \"Risnes profile/Number of points=12\"");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["parameters"]["Risnes profile"]["Number of points"], 12);
}

TEST_F(Cli, AFolderGivenAsTheCaseFileIsRefused) {
  expect_rejected(run_cli("run " + dir_.string()),
                  {"'" + dir_.string() + "' is a folder, not a case file"});
}

// 1e-320 is a real number (a subnormal double); what is wrong with it is its size.
TEST_F(Cli, ASubnormalRealIsOutOfRangeNotMalformed) {
  const auto out = dir_ / "never";
  const auto r =
      run_cli("run " + demo() + " --output " + out.string() + " --set \"Rock/Cohesion=1e-320\"");
  expect_rejected(r, {"parameter 'Rock/Cohesion' = '1e-320' is out of range", "2.2e-308"});
  EXPECT_EQ(r.output.find("a real number"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // The smallest normal double and zero are in range.
  for (const char* value : {"2.3e-308", "0"})
    EXPECT_EQ(run_cli("run " + demo() + " --quiet --overwrite --output " + out.string() +
                      " --set \"Rock/Cohesion=" + value + "\"")
                  .exit_code,
              0)
        << value;
}

// A folder that cannot be made or written into is a mistake on the command line, not a failed
// run. (Tests may run as root, who may write anywhere a file system allows: hence a file as a
// parent and /proc.)
TEST_F(Cli, AnOutputFolderThatCannotBeWrittenIsBadInput) {
  const auto file = write_case("plain-file", "not a folder\n");
  for (const std::string& output :
       {file + "/x", std::string("/proc/sandbridge-x"), std::string("/proc/self/sandbridge-x")})
    expect_rejected(run_cli("run " + demo() + " --quiet --output " + output),
                    {"--output '" + output + "'"});
  // A folder without write permission (which root ignores).
  const fs::path read_only = dir_ / "read-only";
  fs::create_directories(read_only);
  fs::permissions(read_only, fs::perms::owner_read | fs::perms::owner_exec);
  if (::geteuid() != 0)
    expect_rejected(run_cli("run " + demo() + " --quiet --output " + read_only.string()),
                    {"--output '" + read_only.string() + "' is not writable"});
  fs::permissions(read_only, fs::perms::owner_all);
}

// A case written before the equilibrium controls and the SDP rigs' friction moved is told where
// they went, not given the nearest key of the old section.
TEST_F(Cli, AKeyThatMovedIsAnsweredWithItsNewHome) {
  const std::string sanding =
      std::string(SANDBRIDGE_SOURCE_DIR) + "/cases/twc-risnes/twc-risnes-small.prm";
  const std::map<std::string, std::string> moved = {
      {"Sanding test/max equilibrium steps=1000", "Equilibrium/max steps"},
      {"Undrained compression/max steps=1000", "Equilibrium/max steps"},
      {"Walls/servo max velocity=0.2", "Equilibrium/servo max velocity"},
      {"Consolidation/stress tolerance=0.01", "Equilibrium/stress tolerance"},
      {"Calibration/unbalanced force tolerance=0.01", "Equilibrium/unbalanced force tolerance"},
      {"SDP triaxial/friction=0.3", "Contact/friction"},
      {"Oedometer/friction=0.3", "Contact/friction"},
  };
  for (const auto& [assignment, new_home] : moved) {
    const std::string path = assignment.substr(0, assignment.find('='));
    const auto r = run_cli("run " + sanding + " --set \"" + assignment + "\"");
    expect_rejected(r, {"unknown parameter '" + path + "'", "moved to '" + new_home + "'"});
    EXPECT_EQ(r.output.find("did you mean"), std::string::npos) << r.output;
  }
  // In a case file too, with its line.
  const auto path = write_case("moved.prm",
                               "set Scene = sdp-oedometer\nsubsection Oedometer\n"
                               "  set max equilibrium steps = 1000\nend\n");
  expect_rejected(run_cli("run " + path), {"moved.prm:3", "moved to 'Equilibrium/max steps'"});
  // A key of another name in an old section still gets the nearest one.
  expect_rejected(run_cli("run " + sanding + " --set \"Sanding test/flwo=false\""),
                  {"did you mean 'Sanding test/flow'"});
}
