#pragma once
// Checks on smg report's output shared by the report tests: shell quoting, complete PNG and SVG
// figures, the references of a page (files; links within it are checked against its anchors), a stub plotting script, the suites that share one report,
// Python code run against the plotting module.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace smg::testing {

inline std::string quote(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

struct PngSize {
  bool valid = false;
  std::uint32_t width = 0, height = 0;
};

/// Checks the PNG signature, that the first chunk is a 13-byte IHDR and that the file
/// ends with the IEND chunk (so it is complete); returns the IHDR width and height.
inline PngSize png_size(const std::filesystem::path& p) {
  const std::string b = read_text(p);
  PngSize s;
  if (b.size() < 45 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return s;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(std::uint8_t(b[at])) << 24) | (std::uint32_t(std::uint8_t(b[at + 1])) << 16) |
           (std::uint32_t(std::uint8_t(b[at + 2])) << 8) | std::uint32_t(std::uint8_t(b[at + 3]));
  };
  if (be32(8) != 13 || b.compare(12, 4, "IHDR") != 0) return s;
  if (b.compare(b.size() - 8, 4, "IEND") != 0) return s;
  s.valid = true;
  s.width = be32(16);
  s.height = be32(20);
  return s;
}

/// A plotting script that writes an empty file for every figure and format asked for (for
/// checks of the result files and the page, not of the figures).
inline std::string stub_plotter() { return source_path("tests/stub_plots.py"); }

/// A report that the tests of a suite share: where it is and how `smg report` ended.
struct SharedReport {
  std::filesystem::path dir;
  CliResult result;
};

/// `smg report ARGS... --out DIR/report` (ARGS unquoted). Under ctest, the run of the fixture
/// `name` (CMakeLists.txt: tests/report_fixture.sh into $SMG_REPORT_FIXTURES/name, with the same
/// ARGS, which is checked); otherwise run here, into `scratch`.
inline SharedReport shared_report(const std::string& name, const std::vector<std::string>& args,
                                  const std::filesystem::path& scratch) {
  std::string listed, quoted;
  for (const std::string& a : args) listed += a + "\n", quoted += " " + quote(a);
  if (const char* fixtures = std::getenv("SMG_REPORT_FIXTURES")) {
    const std::filesystem::path dir = std::filesystem::path(fixtures) / name;
    SharedReport r{dir / "report", {}};
    if (read_text(dir / "args") != listed) {
      r.result.err = "the fixture " + dir.string() + " ran other arguments than the suite's:\n" +
                     read_text(dir / "args") + "instead of\n" + listed;
      return r;  // exit code −1
    }
    r.result.exit_code = std::stoi(read_text(dir / "exit_code"));
    r.result.out = read_text(dir / "stdout");
    r.result.err = read_text(dir / "stderr");
    return r;
  }
  return {scratch / "report", run_smg(quoted.substr(1) + " --out " + quote(scratch / "report"))};
}

/// The tests of a suite that share one `smg report` run (shared_report): Run names the ctest
/// fixture (`static constexpr const char* name`) and gives the arguments (`static
/// std::vector<std::string> args()`). Suites with the same Run read the same report.
template <class Run>
class SharedReportSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    shared_ = std::make_unique<SharedReport>(shared_report(Run::name, Run::args(), dir_->path()));
  }
  static void TearDownTestSuite() {
    shared_.reset();
    dir_.reset();
  }
  static std::filesystem::path report() { return shared_->dir; }
  static const CliResult& result() { return shared_->result; }

 private:
  inline static std::unique_ptr<TempDir> dir_;
  inline static std::unique_ptr<SharedReport> shared_;
};

/// The report of the bundled Example 2 + 4 (the ctest fixture example2 of CMakeLists.txt).
struct Example2Report {
  static constexpr const char* name = "example2";
  static std::vector<std::string> args() {
    return {"report", source_path("scenarios/example2_50_users.toml"), "--quiet"};
  }
};

inline constexpr const char* kPython = "/usr/bin/python3";

/// Runs Python code that has `plots`, the plotting module imported from its file (without
/// the compiled smg module), and `report`, the report's directory.
inline CliResult python_with_plots(const std::filesystem::path& report, const std::string& code) {
  TempDir work;
  write_text(work / "check.py",
             "import importlib.util, sys\n"
             "spec = importlib.util.spec_from_file_location('plots', sys.argv[1])\n"
             "plots = importlib.util.module_from_spec(spec)\n"
             "spec.loader.exec_module(plots)\n"
             "report = sys.argv[2]\n" +
                 code);
  return run_command(std::string(kPython) + " " + quote(work / "check.py") + " " +
                     quote(source_path("python/smg/plots.py")) + " " + quote(report));
}

/// Every src="…" and href="…" of a page.
inline std::vector<std::string> references(const std::string& html) {
  std::vector<std::string> out;
  const std::regex attr(R"re((?:src|href)\s*=\s*"([^"]*)")re", std::regex::icase);
  for (auto it = std::sregex_iterator(html.begin(), html.end(), attr); it != std::sregex_iterator(); ++it) {
    const std::string ref = (*it)[1].str();
    if (!ref.empty() && ref.front() == '#') {  // a link within the page (its contents): the anchor must be there
      EXPECT_NE(html.find("id=\"" + ref.substr(1) + "\""), std::string::npos) << ref << " has no anchor";
      continue;
    }
    out.push_back(ref);
  }
  return out;
}

/// A PNG figure's size: at 200 dpi a 7.5-inch figure is 1500 pixels wide.
inline void expect_printable_png(const std::filesystem::path& file) {
  const PngSize s = png_size(file);
  ASSERT_TRUE(s.valid) << file << " is not a complete PNG";
  EXPECT_GE(s.width, 1000u) << file;
  EXPECT_LE(s.width, 3000u) << file;
  EXPECT_GE(s.height, 700u) << file;
  EXPECT_LE(s.height, 4000u) << file;
  EXPECT_GT(std::filesystem::file_size(file), 20'000u) << file << " is too small to hold a drawn figure";
}

/// An SVG figure: XML with an <svg> root, complete, and without a date.
inline void expect_svg(const std::filesystem::path& file) {
  const std::string svg = read_text(file);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << file;
  EXPECT_NE(svg.find("<svg"), std::string::npos) << file;
  EXPECT_EQ(svg.substr(svg.find_last_not_of("\n") - 5, 6), "</svg>") << file;
  EXPECT_EQ(svg.find("<dc:date>"), std::string::npos) << file << " carries a date, so it is not reproducible";
}

}  // namespace smg::testing
