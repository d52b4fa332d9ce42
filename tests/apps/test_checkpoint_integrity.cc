// Checkpoints that cannot lie, through `sandbridge run` as a user runs it, on the cut-down
// dem-box-consolidation case of test_resume.cc with a checkpoint every 2000 steps:
// - 8 changed bytes in the particle positions of the newest checkpoint of a killed run: --resume
//   says so on stderr, falls back to the previous checkpoint and ends with the summary results of
//   a run that was never interrupted;
// - both checkpoints damaged (one with changed bytes, one cut short): refused with exit 2, naming
//   both and why;
// - a disk that fills up while the run writes a checkpoint (a preloaded library makes the C
//   library's writes fail with ENOSPC after a budget of bytes): exit 1 with "no space left", no
//   crash, no partial file, the previous checkpoint intact, and the run resumes from it to the
//   results of an uninterrupted run;
// - the same on a real 20 KiB tmpfs, where the system allows this process to mount one.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.h"
#include "dem/io/checkpoint_file.h"
#include "kill_and_resume.h"

namespace fs = std::filesystem;

namespace {

using sandbridge::testing::CliResult;
using sandbridge::testing::run_cli;
using sandbridge::testing::shell_words;
using sandbridge::testing::slurp;
using sandbridge::testing::summary_results;

constexpr long kInterval = 2000;  // steps between checkpoints

// The case of test_resume.cc, its checkpoints by steps so that where they fall does not depend
// on the machine's speed.
std::vector<std::string> case_arguments(bool checkpoints) {
  std::vector<std::string> sets = sandbridge::testing::bonded_consolidation_sets();
  sets.push_back("Checkpoint/interval seconds=0");
  sets.push_back("Checkpoint/interval steps=" + std::to_string(checkpoints ? kInterval : 0));
  return sandbridge::testing::run_case_arguments("dem-box-consolidation/dem-box-consolidation.prm",
                                                 sets);
}

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Where the bytes of a dataset are in an HDF5 file (its raw data, contiguous).
struct Extent {
  haddr_t offset = HADDR_UNDEF;
  hsize_t size = 0;
};

Extent dataset_extent(const fs::path& file, const std::string& dataset) {
  Extent e;
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t set = h5 >= 0 ? H5Dopen2(h5, dataset.c_str(), H5P_DEFAULT) : -1;
  if (set >= 0) {
    e.offset = H5Dget_offset(set);
    e.size = H5Dget_storage_size(set);
    H5Dclose(set);
  }
  if (h5 >= 0)
    H5Fclose(h5);
  return e;
}

// Changes 8 bytes in the middle of `dataset` of `file` (each byte xor 0x5A), in place.
void damage_dataset(const fs::path& file, const std::string& dataset) {
  const Extent e = dataset_extent(file, dataset);
  ASSERT_NE(e.offset, HADDR_UNDEF) << dataset << " of " << file;
  ASSERT_GE(e.size, 8u);
  std::string bytes = read_bytes(file);
  for (std::size_t k = 0; k < 8; ++k) {
    char& c = bytes[e.offset + e.size / 2 + k];
    c = static_cast<char>(c ^ 0x5A);
  }
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

// The two checkpoints a killed run leaves: the newest and the one before it.
struct Survivors {
  fs::path newest, previous;
};

class ResumeIntegrity : public sandbridge::testing::RunFolderTest {
 protected:
  // A run with checkpoints, killed once it has written its second; its folder is `run`.
  Survivors killed_run(const fs::path& run) {
    auto args = case_arguments(true);
    args.insert(args.end(), {"--output", run.string()});
    const long step = sandbridge::testing::kill_after_checkpoint(args, run, kInterval);
    EXPECT_GE(step, 2 * kInterval);
    const auto files = sandbridge::bridge::checkpoints_newest_first(run);
    EXPECT_EQ(files.size(), 2u) << "the newest checkpoint and the one before it are kept";
    if (files.size() < 2)
      return {};
    EXPECT_EQ(sandbridge::dem::verify_checkpoint(files[1]).step,
              sandbridge::dem::verify_checkpoint(files[0]).step - kInterval);
    return {files[0], files[1]};
  }
};

TEST_F(ResumeIntegrity, DamagedNewestCheckpointFallsBackToThePreviousOne) {
  const fs::path straight = dir_ / "straight", killed = dir_ / "killed", both = dir_ / "both";
  double seconds = 0.0;
  ASSERT_NO_FATAL_FAILURE(
      sandbridge::testing::run_uninterrupted(case_arguments(false), straight, seconds));
  const Survivors s = killed_run(killed);
  ASSERT_FALSE(s.previous.empty());
  fs::copy(killed, both, fs::copy_options::recursive);

  // 8 bytes in the middle of the particles' x coordinates of the newest checkpoint; and the
  // partial file a kill in the middle of the next write leaves.
  ASSERT_NO_FATAL_FAILURE(damage_dataset(s.newest, "/dem/particles/x"));
  const fs::path partial = s.newest.string() + ".partial";
  std::ofstream(partial) << "interrupted";
  const CliResult r = sandbridge::testing::resume(killed);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string expected = "checkpoint " + s.newest.filename().string() + " is damaged (" +
                               s.newest.string() +
                               ":/dem/particles/x does not match its checksum (CRC-32 0x";
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("; resuming from " + s.previous.string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5"), std::string::npos) << r.output;
  EXPECT_NE(slurp(killed / "log.txt").find("resuming from " + s.previous.string()),
            std::string::npos);
  const auto summary = nlohmann::json::parse(slurp(killed / "summary.json"));
  EXPECT_EQ(summary["resumed_from"], s.previous.string());
  EXPECT_EQ(summary_results(straight), summary_results(killed))
      << summary_results(straight).dump(1) << "\n"
      << summary_results(killed).dump(1);
  EXPECT_GT(summary_results(killed)["bonds_broken"].get<long>(), 0);
  // The damaged checkpoint and the partial file went with the first checkpoint the resumed run
  // wrote.
  EXPECT_FALSE(fs::exists(s.newest));
  EXPECT_FALSE(fs::exists(partial));

  // Both damaged: the newest cut to half its length (HDF5 cannot open it), the previous one with
  // 8 changed bytes in its particle velocities. Nothing to resume from: exit 2, both named.
  const fs::path newest = both / "checkpoints" / s.newest.filename();
  const fs::path previous = both / "checkpoints" / s.previous.filename();
  const std::string bytes = read_bytes(newest);
  std::ofstream(newest, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  ASSERT_NO_FATAL_FAILURE(damage_dataset(previous, "/dem/particles/vz"));
  const CliResult refused = sandbridge::testing::resume(both);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  for (const std::string& fragment :
       {"--resume '" + both.string() + "': no intact checkpoint: checkpoint " +
            newest.filename().string() + " is damaged (checkpoint '" + newest.string() +
            "' is not a readable HDF5 file",
        "checkpoint " + previous.filename().string() + " is damaged (" + previous.string() +
            ":/dem/particles/vz does not match its checksum",
        std::string("the run cannot be continued; start it again")})
    EXPECT_NE(refused.output.find(fragment), std::string::npos) << fragment << "\n"
                                                                << refused.output;
  EXPECT_EQ(refused.output.find("HDF5-DIAG"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(both / "summary.json"));
  EXPECT_TRUE(fs::exists(newest) && fs::exists(previous));  // left for whoever looks into it
}

// Sets environment variables for the lifetime of the object (for the processes it starts).
class ScopedEnvironment {
 public:
  void set(const std::string& name, const std::string& value) {
    ::setenv(name.c_str(), value.c_str(), 1);
    names_.push_back(name);
  }
  ~ScopedEnvironment() {
    for (const auto& n : names_)
      ::unsetenv(n.c_str());
  }

 private:
  std::vector<std::string> names_;
};

TEST_F(ResumeIntegrity, DiskFullWhileWritingACheckpointFailsCleanlyAndTheRunResumes) {
  const fs::path straight = dir_ / "straight", full = dir_ / "full";
  // The reference, with checkpoints: their size sets the budget.
  const CliResult reference = sandbridge::testing::run_into(case_arguments(true), straight);
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  const fs::path last = sandbridge::bridge::newest_checkpoint(straight);
  ASSERT_FALSE(last.empty());
  const auto size = static_cast<long long>(fs::file_size(last));

  // The disk takes one and a half checkpoints: the first fits, the next one (or, the files
  // growing with the contacts, the one after) finds the disk full half way.
  CliResult r;
  {
    ScopedEnvironment environment;
    environment.set("LD_PRELOAD", FULL_DISK_PRELOAD);
    environment.set("SANDBRIDGE_FULL_DISK_DIR", full.string());
    environment.set("SANDBRIDGE_FULL_DISK_COUNT", "/checkpoints/");
    environment.set("SANDBRIDGE_FULL_DISK_AFTER", std::to_string(size * 3 / 2));
    r = sandbridge::testing::run_into(case_arguments(true), full);
  }
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("sandbridge run: error: the run failed in phase '"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("not written: cannot write checkpoint "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no space left on device"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << r.output;

  const auto files = sandbridge::bridge::checkpoints_newest_first(full);
  ASSERT_GE(files.size(), 1u);
  EXPECT_NE(r.output.find("the previous checkpoint '" + files[0].string() + "' is kept"),
            std::string::npos)
      << r.output;
  for (const auto& entry : fs::directory_iterator(full / "checkpoints"))
    EXPECT_EQ(entry.path().extension(), ".h5") << "left behind: " << entry.path();
  EXPECT_NO_THROW(sandbridge::dem::verify_checkpoint(files[0]));

  // Space again: the run continues from the checkpoint it kept and ends as the reference.
  const CliResult resumed = sandbridge::testing::resume(full);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(nlohmann::json::parse(slurp(full / "summary.json"))["resumed_from"], files[0].string());
  EXPECT_EQ(summary_results(straight), summary_results(full));
}

// A full disk while a particle snapshot is written: the snapshot is built in memory and written
// whole (dem/io/hdf5_file_image.h), so the run fails with the reason instead of crashing in HDF5
// (exit 139 before), and leaves no partial snapshot.
TEST_F(ResumeIntegrity, DiskFullWhileWritingASnapshotFailsCleanly) {
  const fs::path full = dir_ / "full";
  CliResult r;
  {
    ScopedEnvironment environment;
    environment.set("LD_PRELOAD", FULL_DISK_PRELOAD);
    environment.set("SANDBRIDGE_FULL_DISK_DIR", full.string());
    environment.set("SANDBRIDGE_FULL_DISK_COUNT", "/particles/");
    environment.set("SANDBRIDGE_FULL_DISK_AFTER", "4096");
    r = sandbridge::testing::run_into(case_arguments(true), full);
  }
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write snapshot "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no space left on device"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << r.output;
  for (const auto& entry : fs::directory_iterator(full / "particles"))
    EXPECT_NE(entry.path().extension(), ".partial") << "left behind: " << entry.path();
}

// The reproduction of the issue on a real full file system: a 20 KiB tmpfs, mounted in a mount
// namespace of its own (root, or an unprivileged user namespace where the system allows them).
TEST_F(ResumeIntegrity, RealTinyFileSystemFailsWithNoSpaceLeft) {
  const fs::path mount = dir_ / "tmpfs";
  fs::create_directories(mount);
  // The commands as a script, so that no quoting stands between them and the inner shell.
  const fs::path script = dir_ / "tiny-disk.sh";
  std::ofstream(script) << "mount -t tmpfs -o size=20k tmpfs '" << mount.string() << "' || exit\n'"
                        << SANDBRIDGE_EXECUTABLE << "' " << shell_words(case_arguments(true))
                        << " --output '" << (mount / "o").string() << "' 2>&1\necho \"exit $?\"\n";
  std::string output;
  for (const char* unshare : {"unshare --mount", "unshare --user --map-root-user --mount"}) {
    const std::string command = std::string(unshare) + " sh " + script.string() + " 2>&1";
    FILE* pipe = ::popen(command.c_str(), "r");
    char buffer[512];
    output.clear();
    while (pipe && std::fgets(buffer, sizeof buffer, pipe))
      output += buffer;
    if (pipe)
      ::pclose(pipe);
    if (output.find("exit ") != std::string::npos)
      break;
  }
  if (output.find("exit ") == std::string::npos)
    GTEST_SKIP() << "no tmpfs can be mounted here: " << output;
  // The first write that fails here is the first particle snapshot's: a clean failure with the
  // reason, no HDF5 error stack.
  EXPECT_NE(output.find("exit 1\n"), std::string::npos) << output;
  EXPECT_NE(output.find("no space left"), std::string::npos) << output;
  EXPECT_EQ(output.find("HDF5-DIAG"), std::string::npos) << output;
}

}  // namespace
