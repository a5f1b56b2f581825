// smg report FILE --out DIR: runs the jobs a scenario calls for (app/report.hpp), writes their
// result files, has the plotting script draw the figures from them and writes DIR/index.html
// (results/report_files.hpp, docs/report.md).
#include <memory>

#include <fmt/format.h>

#include "smg/app/report.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/plotter.hpp"
#include "smg/results/report_files.hpp"
#include "smg/util/error.hpp"

namespace smg::cli {
namespace {

struct ReportArgs {
  std::string file;
  std::string out;
  std::string plotter;
  std::string python = "/usr/bin/python3";
  std::string theta_stage;
  std::string track_users;
  Logging logging;
  app::ReportSettings settings;
};

void run_report(ReportArgs& args) {
  // Everything is checked before anything is written.
  if (!args.theta_stage.empty()) {
    const std::vector<double> v = parse_list(args.theta_stage, "theta_stage");
    if (v.size() != 2 || v[0] != static_cast<int>(v[0]))
      throw SettingsError("theta_stage", fmt::format("\"{}\" must be T,OMEGA with T a stage", args.theta_stage));
    args.settings.theta_stage = static_cast<int>(v[0]);
    args.settings.theta_omega = v[1];
  }
  if (!args.track_users.empty()) args.settings.track_users = parse_users(args.track_users, "track_users");
  args.settings.validate();
  const Scenario scenario = load_scenario(args.file);
  if (!args.out.empty()) check_output_directory(args.out);  // before the run, not after it
  (void)app::plan_report(scenario, args.settings);
  ReportOutput output;
  output.dir = args.out;
  output.scenario_file = args.file;
  output.plotter = find_plotter(args.plotter);
  check_python(args.python);
  output.python = args.python;
  output.pdf = args.settings.pdf;
  const app::ProgressCallback progress = progress_printer(args.logging, "report");
  if (progress) output.step = [&progress](const std::string& what) { progress({what, 0, 0, {}, true}); };
  const app::ReportResults results = app::run_report(scenario, args.settings, progress);
  if (!writes_results()) return;  // another process of an mpirun writes them (docs/parallel.md)
  const std::size_t figures = write_report(output, scenario, results);
  fmt::print("report: {} ({} figures)\n", (output.dir / "index.html").string(), figures);
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  app::ReportSettings& s = args->settings;
  CLI::App* cmd =
      app.add_subcommand("report", "Solve a scenario, draw its figures and write a self-contained HTML report");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option(
         "--out", args->out,
         "Directory for the report: index.html, figures/, solve/, fip/, price/, price_without_storage/, learn/")
      ->required();
  add_options(*cmd, app::report_options(), s);
  add_setting(*cmd, "theta_stage", args->theta_stage,
              "Stage game T,OMEGA of the theta-against-demand figure, e.g. 1,0 (default: stage 1, level nearest 0)");
  add_setting(*cmd, "track_users", args->track_users,
              "Users whose classes of identical users the learning panels follow, e.g. 1,241,300 (default: the "
              "classes whose policy changes the most, every storage class among them)");
  cmd->add_flag("--pdf", s.pdf, "The figures also as PDF (they are always PNG and SVG)");
  cmd->add_flag("--storage-comparison,!--no-storage-comparison", s.storage_comparison,
                "Where the storage game is priced and some user has a battery, price the same users without "
                "batteries too and draw the value of storage (default on; --no-storage-comparison leaves it out)");
  add_setting(*cmd, "plotter", args->plotter,
              "The plotting script (default: share/smg/plots.py beside the binary, else smg's source tree)");
  add_setting(*cmd, "python", args->python, "Python 3 with matplotlib that runs it (default /usr/bin/python3)");
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] { run_report(*args); });
}

}  // namespace smg::cli
