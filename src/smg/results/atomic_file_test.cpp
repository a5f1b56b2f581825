#include "smg/results/atomic_file.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "cli_runner.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::TempDir;
using testing::write_text;

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(OutputDirectory, ReplacesTheEarlierDirectoryWholeWithoutItsStaleFiles) {
  TempDir tmp;
  fs::create_directories(tmp / "out");
  write_text(tmp / "out" / "stale.csv", "from an earlier run");
  write_text(tmp / "out" / "summary.json", "old");
  {
    OutputDirectory out(tmp / "out");
    EXPECT_NE(out.path(), tmp / "out");
    write_file_atomically(out.path() / "summary.json", "new");
    EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "old");  // nothing visible before commit
    out.commit();
  }
  EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "new");
  EXPECT_FALSE(fs::exists(tmp / "out" / "stale.csv"));
  EXPECT_EQ(entries(tmp.path()), 1u) << "a temporary directory is left";
}

TEST(OutputDirectory, AFailedRunLeavesTheEarlierDirectoryAsItWas) {
  TempDir tmp;
  fs::create_directories(tmp / "out");
  write_text(tmp / "out" / "summary.json", "old");
  try {
    OutputDirectory out(tmp / "out");
    write_file_atomically(out.path() / "summary.json", "new");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "old");
  EXPECT_EQ(entries(tmp / "out"), 1u);
  EXPECT_EQ(entries(tmp.path()), 1u) << "a temporary directory is left";
}

TEST(OutputDirectory, CreatesANewDirectoryWithItsParents) {
  TempDir tmp;
  {
    OutputDirectory out(tmp / "a" / "b");
    write_file_atomically(out.path() / "x.txt", "x");
    out.commit();
  }
  EXPECT_EQ(read_text(tmp / "a" / "b" / "x.txt"), "x");
  EXPECT_EQ(entries(tmp / "a"), 1u);
}

TEST(OutputDirectory, RefusesAFileInTheWay) {
  TempDir tmp;
  write_text(tmp / "out", "a file");
  try {
    OutputDirectory out(tmp / "out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exists and is not a directory"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text(tmp / "out"), "a file");
}

TEST(OutputDirectory, RemovesWhatAKilledRunLeftBeside) {
  TempDir tmp;
  // PID 2^22 + 1 is above Linux's pid_max: no such process.
  fs::create_directories(tmp / ".out.4194305.0.tmp" / "solve");
  fs::create_directories(tmp / ".other.4194305.0.tmp");
  {
    OutputDirectory out(tmp / "out");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(tmp / ".out.4194305.0.tmp"));
  EXPECT_TRUE(fs::exists(tmp / ".other.4194305.0.tmp"));  // not this target's
}

}  // namespace
}  // namespace smg
