#pragma once
// The directory of `smg report` (docs/report.md): the jobs' result files, written by the
// same writers as the commands (solve/, fip/, price/, learn/), the figures drawn from them by
// the plotting script (figures/) and the page (index.html), written last.

#include <filesystem>
#include <functional>
#include <string>

#include "smg/app/report.hpp"

namespace smg {

struct ReportOutput {
  std::filesystem::path dir;
  std::string scenario_file;      ///< as the user named it, shown on the page
  std::filesystem::path plotter;  ///< the plotting script (find_plotter)
  std::string python = "/usr/bin/python3";
  bool pdf = false;                              ///< the figures also as PDF
  std::function<void(const std::string&)> step;  ///< told each step ("drawing the figures"), if set
};

/// Writes everything; index.html only once every figure exists. Returns the number of
/// figures. Throws smg::Error.
std::size_t write_report(const ReportOutput& output, const Scenario& scenario, const app::ReportResults& results);

}  // namespace smg
