#include "smg/results/atomic_file.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>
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

/// An earlier output of smg at `dir` with these files (relative path → content).
void earlier_output(const fs::path& dir, const std::map<std::string, std::string>& files) {
  OutputDirectory out(dir);
  for (const auto& [rel, text] : files) {
    fs::create_directories((out.path() / rel).parent_path());
    write_file_atomically(out.path() / rel, text);
  }
  out.commit();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(OutputDirectory, ReplacesTheEarlierDirectoryWholeWithoutItsStaleFiles) {
  TempDir tmp;
  earlier_output(tmp / "out", {{"stale.csv", "from an earlier run"}, {"summary.json", "old"}, {"sub/x.csv", "x"}});
  EXPECT_TRUE(fs::exists(tmp / "out" / kOutputMarker));
  {
    OutputDirectory out(tmp / "out");
    EXPECT_NE(out.path(), tmp / "out");
    write_file_atomically(out.path() / "summary.json", "new");
    EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "old");  // nothing visible before commit
    out.commit();
  }
  EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "new");
  EXPECT_FALSE(fs::exists(tmp / "out" / "stale.csv"));
  EXPECT_FALSE(fs::exists(tmp / "out" / "sub"));
  EXPECT_EQ(entries(tmp.path()), 1u) << "a temporary directory is left";
}

// Issue 25.1: --out DIR replaced a folder of the user's (the scenario, notes) by smg's files.
// A directory is replaced only when it is new, empty or smg's own earlier output with nothing
// added or changed; otherwise it is refused, naming what smg did not write, and left as it was.
TEST(OutputDirectory, RefusesADirectoryHoldingWhatSmgDidNotWrite) {
  TempDir tmp;
  fs::create_directories(tmp / "proj" / "data");
  write_text(tmp / "proj" / "scen.toml", "the user's scenario");
  write_text(tmp / "proj" / "data" / "series.csv", "t,x");
  const std::string e = error_of([&] { OutputDirectory out(tmp / "proj"); });
  EXPECT_NE(e.find("proj: holds what smg did not write (data, scen.toml)"), std::string::npos) << e;
  EXPECT_NE(e.find("e.g. --out " + (tmp / "proj" / "results").string()), std::string::npos) << e;
  EXPECT_EQ(read_text(tmp / "proj" / "scen.toml"), "the user's scenario");
  EXPECT_EQ(entries(tmp / "proj"), 2u);
  EXPECT_EQ(entries(tmp.path()), 1u) << "a temporary directory is left";

  // A file added to, or changed in, smg's earlier output is not smg's to remove either.
  earlier_output(tmp / "out", {{"summary.json", "old"}, {"solve/stages.csv", "t"}});
  write_text(tmp / "out" / "solve" / "notes.txt", "mine");
  EXPECT_NE(error_of([&] { check_output_directory(tmp / "out"); }).find("(solve/notes.txt)"), std::string::npos);
  fs::remove(tmp / "out" / "solve" / "notes.txt");
  write_text(tmp / "out" / "summary.json", "edited by hand");
  EXPECT_NE(error_of([&] { check_output_directory(tmp / "out/"); }).find("summary.json (changed since smg wrote it)"),
            std::string::npos);
  // A manifest written by someone else proves nothing.
  fs::create_directories(tmp / "fake");
  write_text(tmp / "fake" / kOutputMarker, "file\t4\tkeep.txt\n");
  write_text(tmp / "fake" / "keep.txt", "mine");
  EXPECT_NE(error_of([&] { check_output_directory(tmp / "fake"); }).find("smg did not write"), std::string::npos);
  // The current directory, or one that holds it, is never replaced: not even when empty.
  fs::create_directories(tmp / "empty");
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp / "empty");
  const std::string dot = error_of([&] { check_output_directory("."); });
  const std::string parent = error_of([&] { check_output_directory(".."); });
  const std::string pwd = error_of([&] { check_output_directory(tmp / "empty"); });
  fs::current_path(cwd);
  EXPECT_NE(dot.find(".: is the current directory;"), std::string::npos) << dot;
  EXPECT_NE(parent.find("..: is the current directory or holds it;"), std::string::npos) << parent;
  EXPECT_NE(pwd.find("is the current directory"), std::string::npos) << pwd;
  // An empty directory (mkdir out) is fine.
  EXPECT_EQ(error_of([&] { check_output_directory(tmp / "empty"); }), "no error");
}

TEST(OutputDirectory, AFailedRunLeavesTheEarlierDirectoryAsItWas) {
  TempDir tmp;
  earlier_output(tmp / "out", {{"summary.json", "old"}});
  try {
    OutputDirectory out(tmp / "out");
    write_file_atomically(out.path() / "summary.json", "new");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_text(tmp / "out" / "summary.json"), "old");
  EXPECT_EQ(entries(tmp / "out"), 2u);  // and the manifest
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

/// The first line of smg's manifest, as an output directory being written holds it.
std::string read_text_of_marker() {
  TempDir tmp;
  earlier_output(tmp / "out", {});
  return read_text(tmp / "out" / kOutputMarker);
}

TEST(OutputDirectory, RemovesWhatAKilledRunLeftBeside) {
  TempDir tmp;
  // PID 2^22 + 1 is above Linux's pid_max: no such process.
  fs::create_directories(tmp / ".out.4194305.0.tmp" / "solve");
  write_text(tmp / ".out.4194305.0.tmp" / kOutputMarker, read_text_of_marker());
  fs::create_directories(tmp / ".other.4194305.0.tmp");
  fs::create_directories(tmp / ".out.4194305.1.tmp");  // smg's name, but not smg's: no manifest
  {
    OutputDirectory out(tmp / "out");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(tmp / ".out.4194305.0.tmp"));
  EXPECT_TRUE(fs::exists(tmp / ".other.4194305.0.tmp"));  // not this target's
  EXPECT_TRUE(fs::exists(tmp / ".out.4194305.1.tmp"));
}

}  // namespace
}  // namespace smg
